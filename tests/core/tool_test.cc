// Tools from YAML: the shipped tools load with the right TCP and geometry, bad files give
// messages naming the file, the key path and the value. Also the shape helpers of geometry.h
// that tools rely on (bounding radii, mesh loading).
#include "roboplace/core/tool.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "roboplace/core/geometry.h"
#include "test_support.h"

namespace roboplace {
namespace {

using ::testing::AllOf;
using testing::DataPath;
using ::testing::HasSubstr;
using testing::MakeTempDir;
using testing::WriteFile;

template <typename Load>
std::string ErrorOf(Load load) {
  try {
    load();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a std::runtime_error";
  return "";
}

std::string WriteTool(const std::string& yaml) {
  const std::string path = MakeTempDir() + "/tool.yaml";
  WriteFile(path, yaml);
  return path;
}

// The shipped tools are checked for what the planner relies on, not for their exact sizes: the
// TCP's z axis is the approach axis, and the working shape (tube, bit) lies on that axis and ends
// at the TCP. Both tools are mounted across the flange: the approach axis is tool0's +x, some way
// out from the flange face, and the TCP's x axis (roll 0) points from the axis back towards the
// flange, so the roll decides on which side of the trajectory the wrist stands.
const PlacedShape* ShapeEndingAtTcp(const Tool& tool) {
  for (const PlacedShape& placed : tool.geometry) {
    if (placed.shape.kind != ShapeKind::kCylinder) {
      continue;
    }
    const Isometry3 X_TS = tool.X_FT.inverse() * placed.X_LS;
    const bool on_axis = X_TS.linear().col(2).isApprox(Vector3::UnitZ(), 1e-12) &&
                         X_TS.translation().head<2>().norm() < 1e-12;
    if (on_axis && std::abs(X_TS.translation().z() + placed.shape.length / 2) < 1e-12) {
      return &placed;
    }
  }
  return nullptr;
}

// The approach axis crosses in front of the flange: perpendicular to the flange axis (tool0 z),
// along tool0's +x, at a height above the flange face that clears the flange; the TCP's x axis
// is tool0's -z.
void ExpectMountedAcrossTheFlange(const Tool& tool) {
  EXPECT_TRUE(tool.X_FT.linear().col(2).isApprox(Vector3::UnitX(), 1e-12));
  EXPECT_TRUE(tool.X_FT.linear().col(0).isApprox(-Vector3::UnitZ(), 1e-12));
  EXPECT_NEAR(tool.X_FT.translation().y(), 0.0, 1e-15);  // The axis meets the flange axis.
  EXPECT_GT(tool.X_FT.translation().z(), 0.05);
  EXPECT_LT(tool.X_FT.translation().z(), 0.2);
}

TEST(ToolYaml, GuideTubeEndsAtItsTcpAcrossTheFlange) {
  const Tool tool = LoadToolYaml(DataPath("tools/guide_tube.yaml"));
  EXPECT_EQ(tool.name, "guide tube");
  EXPECT_EQ(tool.source, DataPath("tools/guide_tube.yaml"));
  ExpectMountedAcrossTheFlange(tool);
  // The tube straddles the flange axis: its tip is just ahead of it, on tool0's +x side.
  EXPECT_GT(tool.X_FT.translation().x(), 0.0);
  EXPECT_LT(tool.X_FT.translation().x(), 0.1);
  const PlacedShape* tube = ShapeEndingAtTcp(tool);
  ASSERT_NE(tube, nullptr);
  EXPECT_DOUBLE_EQ(tube->shape.radius, 0.012);
}

TEST(ToolYaml, DrillHasAMotorBodyAndAThinBitEndingAtTheTcp) {
  const Tool tool = LoadToolYaml(DataPath("tools/drill.yaml"));
  EXPECT_EQ(tool.name, "drill");
  ExpectMountedAcrossTheFlange(tool);
  // The bit reaches far ahead along the axis: through the tube (0.08 m) and 0.12 m deeper.
  EXPECT_GT(tool.X_FT.translation().x(), 0.2);
  const PlacedShape* bit = ShapeEndingAtTcp(tool);
  ASSERT_NE(bit, nullptr);
  EXPECT_LT(bit->shape.radius, 0.012);  // Fits through the guide tube.
  EXPECT_GT(bit->shape.length, 0.08 + 0.12);
  double widest = 0.0;
  for (const PlacedShape& placed : tool.geometry) {
    widest = std::max(widest, placed.shape.kind == ShapeKind::kBox ? placed.shape.size.x() / 2
                                                                   : placed.shape.radius);
  }
  EXPECT_GE(widest, 0.025);  // The motor body.
}

TEST(ToolYaml, ReadsDegreesAndEveryShapeKind) {
  const std::string path = WriteTool(R"(
name: test tool
tcp: {xyz: [0.01, -0.02, 0.2], rpy_deg: [90, 0, 0]}
geometry:
  - {box: {size: [0.1, 0.2, 0.3]}}
  - {cylinder: {radius: 0.02, length: 0.1}, pose: {xyz: [0, 0, 0.05]}}
  - {sphere: {radius: 0.03}, pose: {rpy_deg: [0, 0, 45]}}
  - {capsule: {radius: 0.01, length: 0.08}, pose: {xyz: [0, 0, 0.1], rpy_deg: [0, 90, 0]}}
)");
  const Tool tool = LoadToolYaml(path);
  EXPECT_EQ(tool.name, "test tool");
  EXPECT_TRUE(tool.X_FT.translation().isApprox(Vector3(0.01, -0.02, 0.2), 1e-15));
  // Roll 90 deg about x: the TCP's z axis is the flange's -y.
  EXPECT_TRUE(tool.X_FT.linear().col(2).isApprox(-Vector3::UnitY(), 1e-15));
  ASSERT_EQ(tool.geometry.size(), 4u);
  EXPECT_EQ(tool.geometry[0].shape.kind, ShapeKind::kBox);
  EXPECT_TRUE(tool.geometry[0].shape.size.isApprox(Vector3(0.1, 0.2, 0.3)));
  EXPECT_TRUE(tool.geometry[0].X_LS.isApprox(Isometry3::Identity()));
  EXPECT_EQ(tool.geometry[1].shape.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ(tool.geometry[1].shape.length, 0.1);
  EXPECT_EQ(tool.geometry[2].shape.kind, ShapeKind::kSphere);
  EXPECT_TRUE(tool.geometry[2].X_LS.linear().isApprox(
      Eigen::AngleAxisd(kPi / 4, Vector3::UnitZ()).toRotationMatrix(), 1e-15));
  EXPECT_EQ(tool.geometry[3].shape.kind, ShapeKind::kCapsule);
  EXPECT_TRUE(tool.geometry[3].X_LS.linear().col(2).isApprox(Vector3::UnitX(), 1e-15));
}

TEST(ToolYaml, NameDefaultsToTheFileStemAndGeometryToNone) {
  const std::string path = WriteTool("tcp: {xyz: [0, 0, 0.1]}\n");
  const Tool tool = LoadToolYaml(path);
  EXPECT_EQ(tool.name, "tool");
  EXPECT_TRUE(tool.geometry.empty());
}

TEST(ToolYamlErrors, MissingFileIsNamed) {
  EXPECT_THAT(ErrorOf([] { LoadToolYaml("/nonexistent/tool.yaml"); }),
              HasSubstr("/nonexistent/tool.yaml: tool file not found"));
}

TEST(ToolYamlErrors, SyntaxErrorNamesTheLine) {
  const std::string path = WriteTool("name: x\ntcp: {xyz: [0, 0, 0.1]\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              AllOf(HasSubstr(path + ": line "), HasSubstr("YAML syntax error")));
}

TEST(ToolYamlErrors, UnknownKeysAreNamedWithTheirPath) {
  std::string path = WriteTool("name: x\ncolour: red\ntcp: {xyz: [0, 0, 0.1]}\n");
  EXPECT_THAT(
      ErrorOf([&] { LoadToolYaml(path); }),
      HasSubstr(path + ": colour: unknown key 'colour' (expected one of name, tcp, geometry)"));
  path = WriteTool("tcp: {xyz: [0, 0, 0.1], rpy: [0, 0, 0]}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": tcp.rpy: unknown key 'rpy' (expected one of xyz, rpy_deg)"));
  path = WriteTool(R"(
tcp: {xyz: [0, 0, 0.1]}
geometry:
  - {sphere: {radius: 0.01}}
  - {cylinder: {radius: 0.01, lenght: 0.1}}
)");
  EXPECT_THAT(
      ErrorOf([&] { LoadToolYaml(path); }),
      HasSubstr(path +
                ": geometry[1].cylinder.lenght: unknown key 'lenght' (expected one of radius, "
                "length)"));
  path = WriteTool("tcp: {xyz: [0, 0, 0.1]}\ngeometry:\n  - {cone: {radius: 0.01}}\n");
  EXPECT_THAT(
      ErrorOf([&] { LoadToolYaml(path); }),
      HasSubstr(path + ": geometry[0].cone: unknown key 'cone' (expected one of box, cylinder, "
                       "sphere, capsule, pose)"));
}

// The tool reader shares the scene's rules (YamlReader): a key given twice is refused, not
// silently overwritten by the second.
TEST(ToolYamlErrors, RepeatedKeysAreRefused) {
  std::string path = WriteTool("tcp: {xyz: [0, 0, 0.1]}\ntcp: {xyz: [0, 0, 0.2]}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }), HasSubstr(path + ": duplicate key 'tcp'"));
  path = WriteTool("tcp: {xyz: [0, 0, 0.1], xyz: [0, 0, 0.2]}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }), HasSubstr(path + ": tcp: duplicate key 'xyz'"));
}

TEST(ToolYamlErrors, NegativeRadiusIsNamedWithItsValue) {
  const std::string path = WriteTool(R"(
name: bad
tcp: {xyz: [0, 0, 0.1]}
geometry:
  - {sphere: {radius: 0.02}}
  - {box: {size: [0.1, 0.1, 0.1]}}
  - {cylinder: {radius: -0.01, length: 0.1}}
)");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": geometry[2].cylinder.radius: must be positive, got -0.01"));
}

TEST(ToolYamlErrors, ZeroAndNonFiniteSizesAreNamed) {
  std::string path = WriteTool("tcp: {}\ngeometry:\n  - {box: {size: [0.1, 0, 0.1]}}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": geometry[0].box.size[1]: must be positive, got 0"));
  path = WriteTool("tcp: {}\ngeometry:\n  - {capsule: {radius: .nan, length: 0.1}}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": geometry[0].capsule.radius: not a finite number: '.nan'"));
  path = WriteTool("tcp: {xyz: [0, .inf, 0]}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": tcp.xyz[1]: not a finite number: '.inf'"));
}

TEST(ToolYamlErrors, MalformedValuesAreNamed) {
  std::string path = WriteTool("tcp: {xyz: [0, 0.1]}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": tcp.xyz: expected a list of 3 numbers, got a list of 2"));
  path = WriteTool("tcp: {xyz: [0, 0, ten]}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": tcp.xyz[2]: not a number: 'ten'"));
  path = WriteTool("name: x\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }), HasSubstr(path + ": missing key 'tcp'"));
  path = WriteTool("tcp: {}\ngeometry:\n  - {pose: {xyz: [0, 0, 0]}}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": geometry[0]: needs one shape key: box, cylinder, sphere, "
                               "capsule"));
  path = WriteTool("tcp: {}\ngeometry:\n  - {sphere: {radius: 0.1}, box: {size: [1, 1, 1]}}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": geometry[0]: holds two shapes ('box' and 'sphere')"));
  path = WriteTool("tcp: {}\ngeometry:\n  - {cylinder: {radius: 0.1}}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": geometry[0].cylinder: missing key 'length'"));
  path = WriteTool("tcp: {}\ngeometry: {sphere: {radius: 0.1}}\n");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }),
              HasSubstr(path + ": geometry: expected a list, got a map"));
  path = WriteTool("");
  EXPECT_THAT(ErrorOf([&] { LoadToolYaml(path); }), HasSubstr(path + ": empty tool file"));
}

// --- geometry.h
// -----------------------------------------------------------------------------------

// The farthest of many sampled surface points; BoundingRadius must match it from above.
double SampledRadius(const PlacedShape& placed, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Shape& s = placed.shape;
  double r = 0.0;
  for (int i = 0; i < 200000; ++i) {
    Vector3 p;
    if (s.kind == ShapeKind::kBox) {
      p = Vector3(u(rng) > 0 ? 0.5 : -0.5, u(rng) > 0 ? 0.5 : -0.5, u(rng) > 0 ? 0.5 : -0.5)
              .cwiseProduct(s.size);
    } else if (s.kind == ShapeKind::kCylinder) {
      const double angle = kPi * u(rng);
      p = Vector3(s.radius * std::cos(angle), s.radius * std::sin(angle),
                  u(rng) > 0 ? s.length / 2 : -s.length / 2);
    } else {
      Vector3 d(u(rng), u(rng), u(rng));
      p = s.radius * d.normalized();
      if (s.kind == ShapeKind::kCapsule) {
        p.z() += u(rng) > 0 ? s.length / 2 : -s.length / 2;
      }
    }
    r = std::max(r, (placed.X_LS * p).norm());
  }
  return r;
}

TEST(Geometry, BoundingRadiusIsTheFarthestPointOfEveryShape) {
  std::mt19937 rng{42};
  std::vector<PlacedShape> shapes(4);
  shapes[0].shape.kind = ShapeKind::kBox;
  shapes[0].shape.size = Vector3(0.1, 0.2, 0.3);
  shapes[1].shape.kind = ShapeKind::kCylinder;
  shapes[1].shape.radius = 0.05;
  shapes[1].shape.length = 0.4;
  shapes[2].shape.kind = ShapeKind::kSphere;
  shapes[2].shape.radius = 0.07;
  shapes[3].shape.kind = ShapeKind::kCapsule;
  shapes[3].shape.radius = 0.02;
  shapes[3].shape.length = 0.3;
  for (PlacedShape& placed : shapes) {
    placed.X_LS = MakePose({0.1, -0.2, 0.05}, {0.3, -0.7, 1.1});
    SCOPED_TRACE(ToString(placed.shape.kind));
    const double sampled = SampledRadius(placed, rng);
    EXPECT_GE(BoundingRadius(placed), sampled - 1e-12);
    EXPECT_NEAR(BoundingRadius(placed), sampled, 1e-4);
  }
}

TEST(Geometry, NamesEveryShapeKind) {
  EXPECT_STREQ(ToString(ShapeKind::kBox), "box");
  EXPECT_STREQ(ToString(ShapeKind::kCylinder), "cylinder");
  EXPECT_STREQ(ToString(ShapeKind::kSphere), "sphere");
  EXPECT_STREQ(ToString(ShapeKind::kCapsule), "capsule");
  EXPECT_STREQ(ToString(ShapeKind::kMesh), "mesh");
}

TEST(Geometry, LoadsAnStlMeshScaledAndNamesBadFiles) {
  const std::string dir = MakeTempDir();
  WriteFile(dir + "/tri.stl",
            "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
            "   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n");
  const TriangleMesh mesh = LoadTriangleMesh(dir + "/tri.stl", Vector3(0.001, 0.002, 1));
  ASSERT_EQ(mesh.triangles.size(), 1u);
  ASSERT_EQ(mesh.vertices.size(), 3u);
  EXPECT_EQ(mesh.source, dir + "/tri.stl");
  double max_x = 0, max_y = 0;
  for (const Vector3& v : mesh.vertices) {
    max_x = std::max(max_x, v.x());
    max_y = std::max(max_y, v.y());
  }
  EXPECT_DOUBLE_EQ(max_x, 0.001);
  EXPECT_DOUBLE_EQ(max_y, 0.002);
  EXPECT_THAT(ErrorOf([&] { LoadTriangleMesh(dir + "/none.stl", Vector3::Ones()); }),
              HasSubstr(dir + "/none.stl: mesh file not found"));
  WriteFile(dir + "/junk.stl", "not a mesh");
  EXPECT_THAT(ErrorOf([&] { LoadTriangleMesh(dir + "/junk.stl", Vector3::Ones()); }),
              HasSubstr(dir + "/junk.stl: cannot read mesh"));
}

}  // namespace
}  // namespace roboplace
