target_sources(coverit_core PRIVATE
  error.cpp
  units.cpp
  subprocess.cpp
)
