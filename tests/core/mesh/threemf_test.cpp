// 3MF reading and writing: round trips, packages built here (a minimal zip writer, so
// that the reader is checked against zips that libzip did not make), transforms,
// components, units, and a corpus of broken packages.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/common/error.hpp"
#include "core/mesh/mesh_io.hpp"
#include "tests/support/test_support.hpp"

namespace coverit {
namespace {

using Entries = std::vector<std::pair<std::string, std::string>>;

std::uint32_t crc32(const std::string& s) {
  std::uint32_t c = 0xffffffffu;
  for (const char ch : s) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void put16(std::string& s, std::uint32_t v) {
  s.push_back(static_cast<char>(v & 0xff));
  s.push_back(static_cast<char>((v >> 8) & 0xff));
}
void put32(std::string& s, std::uint32_t v) {
  put16(s, v & 0xffff);
  put16(s, v >> 16);
}

/// A zip archive with stored (uncompressed) entries.
std::string make_zip(const Entries& entries) {
  std::string out;
  std::string central;
  for (const auto& [name, data] : entries) {
    const auto offset = static_cast<std::uint32_t>(out.size());
    const std::uint32_t crc = crc32(data);
    const auto size = static_cast<std::uint32_t>(data.size());
    const auto name_len = static_cast<std::uint32_t>(name.size());
    put32(out, 0x04034b50);
    put16(out, 20);
    put16(out, 0);  // flags
    put16(out, 0);  // stored
    put16(out, 0);  // time
    put16(out, 0x21);  // date 1980-01-01
    put32(out, crc);
    put32(out, size);
    put32(out, size);
    put16(out, name_len);
    put16(out, 0);
    out += name;
    out += data;

    put32(central, 0x02014b50);
    put16(central, 20);
    put16(central, 20);
    put16(central, 0);
    put16(central, 0);
    put16(central, 0);
    put16(central, 0x21);
    put32(central, crc);
    put32(central, size);
    put32(central, size);
    put16(central, name_len);
    put16(central, 0);  // extra
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, 0);  // external attributes
    put32(central, offset);
    central += name;
  }
  const auto cd_offset = static_cast<std::uint32_t>(out.size());
  out += central;
  put32(out, 0x06054b50);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<std::uint32_t>(entries.size()));
  put16(out, static_cast<std::uint32_t>(entries.size()));
  put32(out, static_cast<std::uint32_t>(central.size()));
  put32(out, cd_offset);
  put16(out, 0);
  return out;
}

const std::string kContentTypes =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">"
    "<Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
    "<Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/></Types>";

std::string rels_to(const std::string& target) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
         "<Relationship Target=\"" +
         target + "\" Id=\"rel0\" Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>"
                  "</Relationships>";
}

/// A package with the usual layout around a model part.
std::string package(const std::string& model, const std::string& part = "3D/3dmodel.model") {
  return make_zip({{"[Content_Types].xml", kContentTypes}, {"_rels/.rels", rels_to("/" + part)}, {part, model}});
}

/// <mesh> of a mesh.
std::string mesh_xml(const Mesh& m) {
  std::string s = "<mesh><vertices>\n";
  for (const Vec3& v : m.vertices)
    s += "<vertex x=\"" + std::to_string(v.x) + "\" y=\"" + std::to_string(v.y) + "\" z=\"" + std::to_string(v.z) +
         "\"/>\n";
  s += "</vertices><triangles>\n";
  for (const Triangle& t : m.faces)
    s += "<triangle v1=\"" + std::to_string(t[0]) + "\" v2=\"" + std::to_string(t[1]) + "\" v3=\"" +
         std::to_string(t[2]) + "\"/>\n";
  return s + "</triangles></mesh>";
}

/// A model with the given resources and build, unit attribute optional.
std::string model_xml(const std::string& resources, const std::string& build, const std::string& unit = "") {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<model " +
         (unit.empty() ? std::string() : "unit=\"" + unit + "\" ") +
         "xml:lang=\"en-US\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
         "<resources>\n" +
         resources + "\n</resources>\n<build>\n" + build + "\n</build>\n</model>\n";
}

std::string object(int id, const Mesh& m) { return "<object id=\"" + std::to_string(id) + "\" type=\"model\">" + mesh_xml(m) + "</object>"; }

void expect_refused(const std::string& bytes, const std::string& word, const std::string& name = "broken.3mf") {
  try {
    const MeshReadResult r = read_3mf(bytes, name);
    ADD_FAILURE() << "accepted, " << r.mesh.num_faces() << " faces; expected an error with '" << word << "'";
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(name), std::string::npos) << what;
    EXPECT_NE(what.find(word), std::string::npos) << "'" << word << "' not in: " << what;
  }
}

void expect_near(Vec3 a, Vec3 b) {
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.z, b.z, 1e-12);
}

// ---- writing and round trips -----------------------------------------------------------

TEST(ThreeMfWrite, RoundTripIsExact) {
  Mesh awkward;
  awkward.vertices = {{0.1, -0.2, 1e-300}, {123456.789, 3.141592653589793, -0.0}, {1.0 / 3.0, 2.0 / 3.0, -1e300},
                      {5e-324, 1.7976931348623157e308, 42}};
  awkward.faces = {{0, 1, 2}, {0, 2, 3}, {1, 3, 2}};
  for (const Mesh& m : {test::unit_cube(), test::tetrahedron(), awkward}) {
    const std::string bytes = write_3mf(m);
    ASSERT_EQ(bytes.substr(0, 4), std::string("PK\x03\x04", 4));
    const MeshReadResult r = read_3mf(bytes, "round.3mf");
    EXPECT_EQ(r.mesh, m);
    ASSERT_TRUE(r.declared_unit.has_value());
    EXPECT_EQ(*r.declared_unit, LengthUnit::Millimetre);
    EXPECT_TRUE(r.warnings.empty());
  }
  // Bit for bit, including the sign of zero.
  EXPECT_TRUE(std::signbit(read_3mf(write_3mf(awkward), "round.3mf").mesh.vertices[1].z));
}

TEST(ThreeMfWrite, SameMeshGivesSameBytes) {
  EXPECT_EQ(write_3mf(test::unit_cube()), write_3mf(test::unit_cube()));
  EXPECT_NE(write_3mf(test::unit_cube()), write_3mf(test::tetrahedron()));
}

TEST(ThreeMfWrite, LargerMeshRoundTrips) {
  // A 40x40 grid of unit squares with irregular coordinates: exercises compression and
  // multi-chunk reads.
  Mesh m;
  const int n = 40;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.push_back({i * 0.37 + j * 1e-7, j / 3.0, std::sin(i * 0.1 + j)});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<VertexIndex>(j * (n + 1) + i);
      const auto b = a + 1;
      const auto c = a + static_cast<VertexIndex>(n + 1);
      m.faces.push_back({a, b, c + 1});
      m.faces.push_back({a, c + 1, c});
    }
  EXPECT_EQ(read_3mf(write_3mf(m), "grid.3mf").mesh, m);
}

// ---- reading packages built here -------------------------------------------------------

TEST(ThreeMfRead, HandBuiltPackageWithoutCompression) {
  const std::string bytes = package(model_xml(object(1, test::tetrahedron()), "<item objectid=\"1\"/>"));
  const MeshReadResult r = read_3mf(bytes, "tet.3mf");
  EXPECT_EQ(r.mesh, test::tetrahedron());
  EXPECT_EQ(r.declared_unit, LengthUnit::Millimetre);
}

TEST(ThreeMfRead, BuildItemTransformUsesRowVectors) {
  // Rotation by +90° about z (x → y), then translation (10, 20, 30):
  // x' = x*m00 + y*m10 + z*m20 + m30 with m00=0 m01=1 m10=-1 m11=0.
  const std::string bytes = package(model_xml(
      object(1, test::tetrahedron()), "<item objectid=\"1\" transform=\"0 1 0 -1 0 0 0 0 1 10 20 30\"/>"));
  const MeshReadResult r = read_3mf(bytes, "moved.3mf");
  ASSERT_EQ(r.mesh.num_vertices(), 4u);
  expect_near(r.mesh.vertices[0], {10, 20, 30});
  expect_near(r.mesh.vertices[1], {10, 21, 30});  // (1,0,0)
  expect_near(r.mesh.vertices[2], {9, 20, 30});   // (0,1,0)
  expect_near(r.mesh.vertices[3], {10, 20, 31});  // (0,0,1)
  EXPECT_EQ(r.mesh.faces, test::tetrahedron().faces);
  EXPECT_GT(signed_volume(r.mesh), 0);
}

TEST(ThreeMfRead, ComponentsAreExpandedAndTransformsComposeInOrder) {
  // Object 2 holds object 1 twice: scaled by 2, and translated by (0,5,0). Item: +10 in x.
  // The component transform applies first: (1,0,0) → (2,0,0) → (12,0,0).
  const std::string resources =
      object(1, test::tetrahedron()) +
      "<object id=\"2\" type=\"model\"><components>"
      "<component objectid=\"1\" transform=\"2 0 0 0 2 0 0 0 2 0 0 0\"/>"
      "<component objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 0 5 0\"/>"
      "</components></object>";
  const std::string bytes =
      package(model_xml(resources, "<item objectid=\"2\" transform=\"1 0 0 0 1 0 0 0 1 10 0 0\"/>"));
  const MeshReadResult r = read_3mf(bytes, "components.3mf");
  ASSERT_EQ(r.mesh.num_vertices(), 8u);
  ASSERT_EQ(r.mesh.num_faces(), 8u);
  expect_near(r.mesh.vertices[1], {12, 0, 0});
  expect_near(r.mesh.vertices[3], {10, 0, 2});
  expect_near(r.mesh.vertices[4], {10, 5, 0});
  expect_near(r.mesh.vertices[5], {11, 5, 0});
  // The second copy's faces index its own vertices.
  EXPECT_EQ(r.mesh.faces[4], (Triangle{4, 6, 5}));
  EXPECT_NEAR(signed_volume(r.mesh), (8.0 + 1.0) / 6.0, 1e-12);
}

TEST(ThreeMfRead, NestedComponentsAndSeveralItemsAreConcatenated) {
  const std::string resources =
      object(5, test::unit_cube()) +
      "<object id=\"6\"><components><component objectid=\"5\" transform=\"1 0 0 0 1 0 0 0 1 0 0 3\"/></components></object>"
      "<object id=\"7\"><components><component objectid=\"6\"/><component objectid=\"5\"/></components></object>";
  const std::string build = "<item objectid=\"7\"/><item objectid=\"5\" transform=\"1 0 0 0 1 0 0 0 1 -5 0 0\"/>";
  const MeshReadResult r = read_3mf(package(model_xml(resources, build)), "nested.3mf");
  ASSERT_EQ(r.mesh.num_vertices(), 24u);
  ASSERT_EQ(r.mesh.num_faces(), 36u);
  EXPECT_EQ(r.mesh.vertices[0], (Vec3{0, 0, 3}));
  EXPECT_EQ(r.mesh.vertices[8], (Vec3{0, 0, 0}));
  EXPECT_EQ(r.mesh.vertices[16], (Vec3{-5, 0, 0}));
  EXPECT_NEAR(signed_volume(r.mesh), 3.0, 1e-12);
}

TEST(ThreeMfRead, MirroringTransformKeepsFacesOutward) {
  const std::string bytes = package(
      model_xml(object(1, test::unit_cube()), "<item objectid=\"1\" transform=\"-1 0 0 0 1 0 0 0 1 0 0 0\"/>"));
  const MeshReadResult r = read_3mf(bytes, "mirror.3mf");
  EXPECT_EQ(r.mesh.vertices[1], (Vec3{-1, 0, 0}));
  EXPECT_NEAR(signed_volume(r.mesh), 1.0, 1e-12);
}

TEST(ThreeMfRead, UnitsAreDeclaredAndScaledWhereLengthUnitLacksThem) {
  struct Case {
    const char* unit;
    LengthUnit declared;
    double scale;
  };
  const Case cases[] = {{"micron", LengthUnit::Millimetre, 0.001}, {"millimeter", LengthUnit::Millimetre, 1},
                        {"centimeter", LengthUnit::Centimetre, 1},  {"inch", LengthUnit::Inch, 1},
                        {"foot", LengthUnit::Inch, 12},             {"meter", LengthUnit::Metre, 1}};
  Mesh m = test::tetrahedron();
  m.vertices[1] = {250, 0, 0};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.unit);
    const std::string bytes = package(model_xml(object(1, m), "<item objectid=\"1\"/>", c.unit));
    const MeshReadResult r = read_3mf(bytes, "units.3mf");
    ASSERT_TRUE(r.declared_unit.has_value());
    EXPECT_EQ(*r.declared_unit, c.declared);
    EXPECT_DOUBLE_EQ(r.mesh.vertices[1].x, 250 * c.scale);
    EXPECT_DOUBLE_EQ(r.mesh.vertices[3].z, c.scale);
  }
  // No unit attribute: millimetres.
  const MeshReadResult r = read_3mf(package(model_xml(object(1, m), "<item objectid=\"1\"/>")), "units.3mf");
  EXPECT_EQ(r.declared_unit, LengthUnit::Millimetre);
  EXPECT_EQ(r.mesh.vertices[1].x, 250);
}

TEST(ThreeMfRead, ModelPartFoundThroughRelationships) {
  const std::string model = model_xml(object(1, test::tetrahedron()), "<item objectid=\"1\"/>");
  const std::string bytes = package(model, "3D/Other Name.model");
  EXPECT_EQ(read_3mf(bytes, "rels.3mf").mesh, test::tetrahedron());
  // No _rels/.rels: the usual part name.
  const std::string no_rels = make_zip({{"[Content_Types].xml", kContentTypes}, {"3D/3dmodel.model", model}});
  EXPECT_EQ(read_3mf(no_rels, "norels.3mf").mesh, test::tetrahedron());
  // Part names are case-insensitive.
  const std::string upper = make_zip({{"_rels/.rels", rels_to("/3D/3dmodel.model")}, {"3D/3DModel.model", model}});
  EXPECT_EQ(read_3mf(upper, "case.3mf").mesh, test::tetrahedron());
}

TEST(ThreeMfRead, PrefixedCoreNamespaceAndForeignElements) {
  std::string model =
      "<?xml version=\"1.0\"?>\n<m:model unit=\"millimeter\" xmlns:m=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\""
      " xmlns:s=\"http://example.com/slicer\">"
      "<m:metadata name=\"Title\">t</m:metadata><m:resources><m:basematerials id=\"9\"/>"
      "<m:object id=\"1\"><m:mesh><m:vertices>"
      "<m:vertex x=\"0\" y=\"0\" z=\"0\"/><s:vertex x=\"nan\" y=\"0\" z=\"0\"/><m:vertex x=\"1\" y=\"0\" z=\"0\"/>"
      "<m:vertex x=\"0\" y=\"1\" z=\"0\"/><m:vertex x=\" +0 \" y=\"0\" z=\"1e0\"/>"
      "</m:vertices><m:triangles><m:triangle v1=\"0\" v2=\"2\" v3=\"1\" pid=\"9\" p1=\"0\"/><m:triangle v1=\"0\" v2=\"1\" v3=\"3\"/>"
      "<m:triangle v1=\"1\" v2=\"2\" v3=\"3\"/><m:triangle v1=\"0\" v2=\"3\" v3=\"2\"/></m:triangles></m:mesh></m:object>"
      "</m:resources><m:build><m:item objectid=\"1\"/></m:build></m:model>";
  EXPECT_EQ(read_3mf(package(model), "prefixed.3mf").mesh, test::tetrahedron());
}

TEST(ThreeMfRead, ProductionExtensionPathsReadOtherParts) {
  const std::string root =
      "<?xml version=\"1.0\"?>\n<model unit=\"millimeter\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\""
      " xmlns:p=\"http://schemas.microsoft.com/3dmanufacturing/production/2015/06\"><resources>"
      "<object id=\"2\"><components><component p:path=\"/3D/Objects/part.model\" objectid=\"1\""
      " transform=\"1 0 0 0 1 0 0 0 1 0 0 7\"/></components></object></resources>"
      "<build><item objectid=\"2\"/></build></model>";
  const std::string part = model_xml(object(1, test::tetrahedron()), "");
  const std::string bytes = make_zip({{"[Content_Types].xml", kContentTypes},
                                      {"_rels/.rels", rels_to("/3D/3dmodel.model")},
                                      {"3D/3dmodel.model", root},
                                      {"3D/Objects/part.model", part}});
  const MeshReadResult r = read_3mf(bytes, "production.3mf");
  ASSERT_EQ(r.mesh.num_faces(), 4u);
  EXPECT_EQ(r.mesh.vertices[3], (Vec3{0, 0, 8}));
}

TEST(ThreeMfRead, SupportObjectsAreLeftOutWithAWarning) {
  const std::string resources = object(1, test::tetrahedron()) + "<object id=\"2\" type=\"support\">" +
                                mesh_xml(test::unit_cube()) + "</object>";
  const MeshReadResult r =
      read_3mf(package(model_xml(resources, "<item objectid=\"1\"/><item objectid=\"2\"/>")), "support.3mf");
  EXPECT_EQ(r.mesh, test::tetrahedron());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("support"), std::string::npos);
}

TEST(ThreeMfRead, CompressedPackageFromLibzipWriter) {
  // write_3mf deflates; read a package with a 3MF-style transform made by it, via a
  // round trip of a translated mesh.
  Mesh m = test::unit_cube();
  for (Vec3& v : m.vertices) v += Vec3{100.25, -3, 0.5};
  EXPECT_EQ(read_3mf(write_3mf(m), "deflated.3mf").mesh, m);
}

// ---- broken packages -------------------------------------------------------------------

const std::string kGood = model_xml(object(1, test::tetrahedron()), "<item objectid=\"1\"/>");

std::string with(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(ThreeMfBroken, EmptyFileAndNotAZip) {
  expect_refused("", "empty");
  std::string garbage;
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) garbage.push_back(static_cast<char>(rng() & 0xff));
  expect_refused(garbage, "not a zip");
  expect_refused("solid x\nendsolid x\n", "not a zip");
  // A PLY file renamed .3mf.
  expect_refused(write_ply_ascii(test::tetrahedron()), "not a zip");
}

TEST(ThreeMfBroken, TruncatedZip) {
  const std::string bytes = write_3mf(test::unit_cube());
  expect_refused(bytes.substr(0, bytes.size() / 2), "zip");
  expect_refused(bytes.substr(0, bytes.size() - 10), "zip");
  expect_refused(bytes.substr(0, 4), "zip");
}

TEST(ThreeMfBroken, ZipWithoutModel) {
  expect_refused(make_zip({{"hello.txt", "hello"}}), "missing model part '3D/3dmodel.model'");
  expect_refused(make_zip({}), "missing model part");
  // The relationship names a part that is not there, and the usual one is absent too.
  expect_refused(make_zip({{"_rels/.rels", rels_to("/3D/elsewhere.model")}}), "missing model part '3D/elsewhere.model'");
}

TEST(ThreeMfBroken, XmlParseErrorNamesPartAndLine) {
  const std::string model = with(kGood, "</resources>", "</resourcez>");
  expect_refused(package(model), "XML");
  expect_refused(package(model), "3D/3dmodel.model");
  // The part and a line number (tinyxml2's) are named.
  try {
    read_3mf(package(model), "broken.3mf");
    ADD_FAILURE() << "accepted";
  } catch (const UserError& e) {
    const std::string what = e.what();
    const std::size_t at = what.find("3D/3dmodel.model:");
    ASSERT_NE(at, std::string::npos) << what;
    EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(what[at + 17]))) << what;
  }
  expect_refused(package("this is not xml"), "XML");
  expect_refused(package(""), "XML");
  expect_refused(make_zip({{"_rels/.rels", "<Relationships"}, {"3D/3dmodel.model", kGood}}), "_rels/.rels");
  expect_refused(package("<?xml version=\"1.0\"?><notmodel/>"), "expected <model>");
}

TEST(ThreeMfBroken, BadVertexCoordinates) {
  expect_refused(package(with(kGood, "x=\"1.000000\"", "x=\"abc\"")), "'abc' is not a number");
  expect_refused(package(with(kGood, "x=\"1.000000\"", "x=\"nan\"")), "NaN");
  expect_refused(package(with(kGood, "x=\"1.000000\"", "x=\"-inf\"")), "not a finite number");
  expect_refused(package(with(kGood, "x=\"1.000000\"", "x=\"1e999\"")), "not a finite number");
  expect_refused(package(with(kGood, "x=\"1.000000\"", "x=\"\"")), "not a number");
  expect_refused(package(with(kGood, "x=\"1.000000\"", "q=\"1\"")), "without coordinate x");
  // The line of the vertex is named: vertex 1 is on line 6 of the model part.
  const std::string model = with(kGood, "x=\"1.000000\"", "x=\"1,5\"");
  const auto line = 1 + std::count(model.begin(), model.begin() + static_cast<long>(model.find("1,5")), '\n');
  expect_refused(package(model), "3D/3dmodel.model:" + std::to_string(line) + ": vertex coordinate x");
}

TEST(ThreeMfBroken, TriangleIndexOutOfRange) {
  expect_refused(package(with(kGood, "v3=\"3\"", "v3=\"4\"")), "out of range");
  expect_refused(package(with(kGood, "v3=\"3\"", "v3=\"-1\"")), "not an index");
  expect_refused(package(with(kGood, "v3=\"3\"", "v4=\"3\"")), "without v3");
}

TEST(ThreeMfBroken, UnknownObjectId) {
  expect_refused(package(with(kGood, "<item objectid=\"1\"/>", "<item objectid=\"2\"/>")), "unknown objectid 2");
  const std::string resources = object(1, test::tetrahedron()) +
                                "<object id=\"3\"><components><component objectid=\"8\"/></components></object>";
  expect_refused(package(model_xml(resources, "<item objectid=\"3\"/>")), "unknown objectid 8");
  expect_refused(package(with(kGood, "<item objectid=\"1\"/>", "<item/>")), "objectid");
  expect_refused(package(model_xml(object(1, test::tetrahedron()) + object(1, test::unit_cube()), "<item objectid=\"1\"/>")),
                 "duplicate object id 1");
}

TEST(ThreeMfBroken, ComponentCycles) {
  const std::string self = "<object id=\"1\"><components><component objectid=\"1\"/></components></object>";
  expect_refused(package(model_xml(self, "<item objectid=\"1\"/>")), "cycle");
  const std::string loop = object(9, test::tetrahedron()) +
                           "<object id=\"1\"><components><component objectid=\"2\"/><component objectid=\"9\"/></components></object>"
                           "<object id=\"2\"><components><component objectid=\"3\"/></components></object>"
                           "<object id=\"3\"><components><component objectid=\"1\"/></components></object>";
  expect_refused(package(model_xml(loop, "<item objectid=\"1\"/>")), "cycle");
}

TEST(ThreeMfBroken, InstancingBombAndDeepNesting) {
  // 40 levels, each holding the previous twice: 2^40 tetrahedra from a tiny file.
  std::string resources = object(1, test::tetrahedron());
  for (int id = 2; id <= 41; ++id)
    resources += "<object id=\"" + std::to_string(id) + "\"><components><component objectid=\"" +
                 std::to_string(id - 1) + "\"/><component objectid=\"" + std::to_string(id - 1) +
                 "\"/></components></object>";
  expect_refused(package(model_xml(resources, "<item objectid=\"41\"/>")), "expands");
  // A chain of 100 levels.
  std::string chain = object(1, test::tetrahedron());
  for (int id = 2; id <= 100; ++id)
    chain += "<object id=\"" + std::to_string(id) + "\"><components><component objectid=\"" + std::to_string(id - 1) +
             "\"/></components></object>";
  expect_refused(package(model_xml(chain, "<item objectid=\"100\"/>")), "nested");
  // The same chain 30 deep is fine.
  std::string shallow = object(1, test::tetrahedron());
  for (int id = 2; id <= 30; ++id)
    shallow += "<object id=\"" + std::to_string(id) + "\"><components><component objectid=\"" +
               std::to_string(id - 1) + "\" transform=\"1 0 0 0 1 0 0 0 1 1 0 0\"/></components></object>";
  const MeshReadResult r = read_3mf(package(model_xml(shallow, "<item objectid=\"30\"/>")), "chain.3mf");
  EXPECT_EQ(r.mesh.vertices[0], (Vec3{29, 0, 0}));
}

TEST(ThreeMfBroken, NoTriangles) {
  expect_refused(package(model_xml(object(1, test::tetrahedron()), "")), "no triangles");
  Mesh points = test::tetrahedron();
  points.faces.clear();
  expect_refused(package(model_xml(object(1, points), "<item objectid=\"1\"/>")), "no triangles");
  expect_refused(package("<?xml version=\"1.0\"?><model/>"), "no triangles");
}

TEST(ThreeMfBroken, BadTransformAndUnit) {
  expect_refused(package(with(kGood, "<item objectid=\"1\"/>", "<item objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 0 0\"/>")),
                 "transform has 11 numbers");
  expect_refused(package(with(kGood, "<item objectid=\"1\"/>", "<item objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 0 0 0 0\"/>")),
                 "more than 12");
  expect_refused(package(with(kGood, "<item objectid=\"1\"/>", "<item objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 0 0 nan\"/>")),
                 "transform value");
  expect_refused(package(model_xml(object(1, test::tetrahedron()), "<item objectid=\"1\"/>", "furlong")),
                 "unknown unit 'furlong'");
}

TEST(ThreeMfBroken, CorruptedEntryData) {
  // A stored entry whose bytes no longer match its CRC.
  std::string bytes = package(kGood);
  const std::size_t at = bytes.find("<triangles>");
  ASSERT_NE(at, std::string::npos);
  bytes[at + 1] = 'T';
  expect_refused(bytes, "corrupt");
}

TEST(ThreeMfBroken, RandomCorruptionNeverCrashes) {
  std::mt19937 rng(99);
  int refused = 0;
  int accepted = 0;
  const std::string zipped = write_3mf(test::unit_cube());
  const std::string model = model_xml(object(1, test::unit_cube()) +
                                          "<object id=\"2\"><components><component objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 0 0 2\"/></components></object>",
                                      "<item objectid=\"2\"/><item objectid=\"1\"/>");
  for (int iteration = 0; iteration < 600; ++iteration) {
    // Bytes of the (deflated) zip, or characters of the XML inside a valid zip.
    const bool in_zip = iteration % 2 == 0;
    std::string s = in_zip ? zipped : model;
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < flips; ++k) s[rng() % s.size()] = static_cast<char>(rng() % 2 ? rng() & 0xff : "<>\"= /0123456789"[rng() % 16]);
    try {
      const MeshReadResult r = read_3mf(in_zip ? s : package(s), "fuzz.3mf");
      for (const Triangle& t : r.mesh.faces)
        for (VertexIndex i : t) ASSERT_LT(i, r.mesh.num_vertices());
      for (const Vec3& v : r.mesh.vertices) ASSERT_TRUE(is_finite(v));
      ++accepted;
    } catch (const UserError& e) {
      ASSERT_NE(std::string(e.what()).find("fuzz.3mf"), std::string::npos);
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace coverit
