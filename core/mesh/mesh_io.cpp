#include "core/mesh/mesh_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <random>

#include "core/common/error.hpp"

namespace coverit {

std::optional<MeshFormat> parse_mesh_format(std::string_view s) {
  if (s == "stl") return MeshFormat::Stl;
  if (s == "obj") return MeshFormat::Obj;
  if (s == "off") return MeshFormat::Off;
  if (s == "ply") return MeshFormat::Ply;
  if (s == "3mf") return MeshFormat::ThreeMf;
  if (s == "auto") return MeshFormat::Auto;
  return std::nullopt;
}

std::string to_string(MeshFormat f) {
  switch (f) {
    case MeshFormat::Auto: return "auto";
    case MeshFormat::Stl: return "stl";
    case MeshFormat::Obj: return "obj";
    case MeshFormat::Off: return "off";
    case MeshFormat::Ply: return "ply";
    case MeshFormat::ThreeMf: return "3mf";
  }
  return "auto";
}

MeshFormat format_from_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  const auto f = parse_mesh_format(ext);
  return f ? *f : MeshFormat::Auto;
}

namespace {

// Guess from the first bytes when the extension says nothing.
MeshFormat sniff(std::string_view b) {
  if (b.substr(0, 4) == std::string_view("PK\x03\x04", 4)) return MeshFormat::ThreeMf;
  if (b.substr(0, 3) == "ply") return MeshFormat::Ply;
  std::size_t i = 0;
  while (i < b.size() && std::isspace(static_cast<unsigned char>(b[i]))) ++i;
  const std::string_view t = b.substr(i, 16);
  if (t.find("OFF") != std::string_view::npos && t.find("OFF") < 6) return MeshFormat::Off;
  if (t.substr(0, 5) == "solid") return MeshFormat::Stl;
  if (t.substr(0, 2) == "v " || t.substr(0, 1) == "#") return MeshFormat::Obj;
  return MeshFormat::Stl;  // binary STL has no magic
}

}  // namespace

std::string read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw UserError(path.string(), 0, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path.string(), 0, std::string("cannot open: ") + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw UserError(path.string(), 0, "cannot read the file size");
  in.seekg(0, std::ios::beg);
  std::string s(static_cast<std::size_t>(size), '\0');
  if (size > 0 && !in.read(s.data(), size)) throw UserError(path.string(), 0, "read error");
  return s;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::random_device rd;
  const std::filesystem::path tmp =
      dir / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw UserError(path.string(), 0, std::string("cannot write: ") + std::strerror(errno));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw UserError(path.string(), 0, "write failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw UserError(path.string(), 0, "cannot replace the file: " + ec.message());
  }
}

LoadResult load_mesh(const std::filesystem::path& path, const LoadOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string name = path.string();
  const std::string bytes = read_file_bytes(path);
  MeshFormat fmt = opt.format;
  if (fmt == MeshFormat::Auto) fmt = format_from_extension(path);
  if (fmt == MeshFormat::Auto) fmt = sniff(bytes);

  LengthUnit unit = opt.unit.value_or(LengthUnit::Millimetre);
  MeshReadResult r;
  switch (fmt) {
    case MeshFormat::Stl: {
      StlReadOptions so;
      so.weld_tolerance = opt.stl_weld_tolerance_mm / mm_per_unit(unit);
      r = read_stl(bytes, name, so);
      break;
    }
    case MeshFormat::Obj: r = read_obj(bytes, name); break;
    case MeshFormat::Off: r = read_off(bytes, name); break;
    case MeshFormat::Ply: r = read_ply(bytes, name); break;
    case MeshFormat::ThreeMf: r = read_3mf(bytes, name); break;
    case MeshFormat::Auto: throw InternalError("mesh format not resolved");
  }

  LoadResult out;
  out.format = fmt;
  out.warnings = std::move(r.warnings);
  out.welded_vertices = r.welded_vertices;
  if (r.declared_unit) {
    if (opt.unit && *opt.unit != *r.declared_unit)
      out.warnings.push_back("the file declares unit " + to_string(*r.declared_unit) + "; --unit " +
                             to_string(*opt.unit) + " overrides it");
    else
      unit = *r.declared_unit;
  }
  out.unit = unit;
  out.mesh = std::move(r.mesh);

  double s = mm_per_unit(unit);
  if (opt.size_mm) {
    if (!(*opt.size_mm > 0) || !std::isfinite(*opt.size_mm))
      throw UserError("--size-mm", 0, "must be a positive number of millimetres");
    const Vec3 ext = bounding_box(out.mesh).size();
    const double largest = std::max({ext.x, ext.y, ext.z});
    if (!(largest > 0)) throw UserError(name, 0, "the mesh has zero extent; --size-mm cannot scale it");
    s = *opt.size_mm / largest;
  }
  if (s != 1.0) scale(out.mesh, s);
  for (const Vec3& v : out.mesh.vertices)
    if (!is_finite(v)) throw UserError(name, 0, "coordinates overflow after scaling to millimetres");
  out.scale_applied = s;
  out.read_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void save_mesh(const Mesh& m, const std::filesystem::path& path, const SaveOptions& opt) {
  MeshFormat fmt = opt.format == MeshFormat::Auto ? format_from_extension(path) : opt.format;
  std::string bytes;
  switch (fmt) {
    case MeshFormat::Stl: bytes = opt.binary ? write_stl_binary(m) : write_stl_ascii(m); break;
    case MeshFormat::Obj: bytes = write_obj(m); break;
    case MeshFormat::Off: bytes = write_off(m); break;
    case MeshFormat::Ply: bytes = opt.binary ? write_ply_binary(m) : write_ply_ascii(m); break;
    case MeshFormat::ThreeMf: bytes = write_3mf(m); break;
    case MeshFormat::Auto:
      throw UserError(path.string(), 0, "unknown mesh format (use .stl, .obj, .off, .ply or .3mf)");
  }
  write_file_atomically(path, bytes);
}

}  // namespace coverit
