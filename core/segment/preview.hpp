#pragma once
// Writing a segmentation: an ASCII PLY with one colour per chart (viewers show face
// colours), and the per-face chart ids as text (one id per line, face order).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh/mesh.hpp"

namespace coverit {

/// A distinct, stable colour for a chart id (golden-ratio hues), RGB 0..255.
std::array<std::uint8_t, 3> chart_colour(std::uint32_t id);

/// The PLY file's bytes: vertices, faces with red/green/blue per face.
std::string write_chart_preview_ply(const Mesh& m, const std::vector<std::uint32_t>& chart_of_face);

/// One chart id per line.
std::string write_face_charts(const std::vector<std::uint32_t>& chart_of_face);

}  // namespace coverit
