// The cell URDF (export.h): the robots' own URDF XML, renamed and attached to a world link at
// their planned bases, with tools, TCP frames and the environment as fixed links.
#include <fmt/format.h>
#include <tinyxml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "roboplace/planner/export.h"

namespace roboplace::planner {
namespace {

namespace fs = std::filesystem;

constexpr char kWorldLink[] = "world";

std::string Number(double value) { return fmt::format("{}", value == 0.0 ? 0.0 : value); }

std::string Triple(const Vector3& v) {
  return Number(v.x()) + " " + Number(v.y()) + " " + Number(v.z());
}

TiXmlElement Origin(const Isometry3& X_AB) {
  TiXmlElement origin("origin");
  origin.SetAttribute("xyz", Triple(X_AB.translation()));
  origin.SetAttribute("rpy", Triple(RpyFromRotation(X_AB.linear())));
  return origin;
}

// The shapes of one placed shape as URDF geometry, each with its origin in the link frame; a
// capsule (no URDF element) as its cylinder and two end spheres.
std::vector<std::pair<Isometry3, TiXmlElement>> Geometries(const PlacedShape& placed,
                                                           const std::string& mesh_uri,
                                                           const Vector3& mesh_scale) {
  std::vector<std::pair<Isometry3, TiXmlElement>> geometries;
  auto add = [&](const Isometry3& X_LS, const char* kind) -> TiXmlElement& {
    TiXmlElement geometry("geometry");
    geometry.InsertEndChild(TiXmlElement(kind));
    geometries.emplace_back(X_LS, geometry);
    return *geometries.back().second.FirstChildElement();
  };
  const Shape& shape = placed.shape;
  switch (shape.kind) {
    case ShapeKind::kBox:
      add(placed.X_LS, "box").SetAttribute("size", Triple(shape.size));
      break;
    case ShapeKind::kSphere:
      add(placed.X_LS, "sphere").SetAttribute("radius", Number(shape.radius));
      break;
    case ShapeKind::kCylinder:
    case ShapeKind::kCapsule: {
      TiXmlElement& cylinder = add(placed.X_LS, "cylinder");
      cylinder.SetAttribute("radius", Number(shape.radius));
      cylinder.SetAttribute("length", Number(shape.length));
      if (shape.kind == ShapeKind::kCapsule) {
        for (const double end : {-0.5, 0.5}) {
          const Isometry3 X_LE = placed.X_LS * Eigen::Translation3d(0, 0, end * shape.length);
          add(X_LE, "sphere").SetAttribute("radius", Number(shape.radius));
        }
      }
      break;
    }
    case ShapeKind::kMesh: {
      TiXmlElement& mesh = add(placed.X_LS, "mesh");
      mesh.SetAttribute("filename", mesh_uri);
      mesh.SetAttribute("scale", Triple(mesh_scale));
      break;
    }
  }
  return geometries;
}

void AddShapes(TiXmlElement* link, const PlacedShape& placed, const std::string& mesh_uri = "",
               const Vector3& mesh_scale = Vector3::Ones()) {
  for (auto& [X_LS, geometry] : Geometries(placed, mesh_uri, mesh_scale)) {
    for (const char* kind : {"visual", "collision"}) {
      TiXmlElement element(kind);
      element.InsertEndChild(Origin(X_LS));
      element.InsertEndChild(geometry);
      link->InsertEndChild(element);
    }
  }
}

TiXmlElement FixedJoint(const std::string& name, const std::string& parent,
                        const std::string& child, const Isometry3& X_PC) {
  TiXmlElement joint("joint");
  joint.SetAttribute("name", name);
  joint.SetAttribute("type", "fixed");
  joint.InsertEndChild(Origin(X_PC));
  TiXmlElement parent_element("parent");
  parent_element.SetAttribute("link", parent);
  joint.InsertEndChild(parent_element);
  TiXmlElement child_element("child");
  child_element.SetAttribute("link", child);
  joint.InsertEndChild(child_element);
  return joint;
}

// The names given so far in the cell, per kind, with who gave them (for the collision message).
class CellNames {
 public:
  void Claim(const std::string& kind, const std::string& name, const std::string& owner) {
    const auto [it, inserted] = names_[kind].emplace(name, owner);
    if (!inserted) {
      throw std::runtime_error(
          fmt::format("cell URDF: {} name '{}' of {} is also the name of a {} of {}; rename the "
                      "robot or the object in the scene",
                      kind, name, owner, kind, it->second));
    }
  }

 private:
  std::map<std::string, std::map<std::string, std::string>> names_;
};

// A mesh URI as the cell URDF keeps it: package://, file:// and absolute paths as written, a
// relative path made absolute against the URDF's folder (the cell URDF is written elsewhere).
std::string MeshUri(const std::string& filename, const fs::path& urdf_folder) {
  if (filename.find("://") != std::string::npos || fs::path(filename).is_absolute()) {
    return filename;
  }
  return "file://" + (urdf_folder / filename).lexically_normal().string();
}

std::string Attribute(const TiXmlElement& element, const char* name) {
  const char* value = element.Attribute(name);
  return value != nullptr ? value : "";
}

// Renames attribute `name` of `element` with the robot's prefix, when present and not empty
// (an unnamed inline material stays unnamed).
void Prefix(TiXmlElement* element, const char* name, const std::string& prefix) {
  if (element != nullptr && !Attribute(*element, name).empty()) {
    element->SetAttribute(name, prefix + Attribute(*element, name));
  }
}

// Robot r's URDF elements, renamed, appended to `cell`; returns the URDF's root link (renamed).
std::string AppendRobot(const Scene& scene, int r, TiXmlElement* cell, CellNames* names) {
  const SceneRobot& robot = scene.robots[r];
  const std::string& path = robot.urdf_path;
  const std::string owner = fmt::format("robot '{}' ({})", robot.name, path);
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) {
    throw std::runtime_error(
        fmt::format("robots[{}].urdf: {}: cannot read the robot's URDF", r, path));
  }
  TiXmlDocument document;
  document.Parse(text.str().c_str());
  if (document.Error()) {
    throw std::runtime_error(fmt::format("{}: not valid XML: {} (line {})", path,
                                         document.ErrorDesc(), document.ErrorRow()));
  }
  const TiXmlElement* root = document.FirstChildElement("robot");
  if (root == nullptr) throw std::runtime_error(path + ": no <robot> element");

  const std::string prefix = CellName(scene, r, "");
  const fs::path folder = fs::absolute(path).parent_path();
  std::vector<std::string> links;
  std::set<std::string> children;
  for (const TiXmlElement* element = root->FirstChildElement(); element != nullptr;
       element = element->NextSiblingElement()) {
    const std::string tag = element->ValueStr();
    if (tag != "link" && tag != "joint" && tag != "material") continue;
    TiXmlElement copy(*element);
    const std::string name = Attribute(copy, "name");
    if (name.empty()) {
      throw std::runtime_error(fmt::format("{}: a <{}> without a name", path, tag));
    }
    Prefix(&copy, "name", prefix);
    names->Claim(tag, prefix + name, owner);
    if (tag == "link") {
      links.push_back(prefix + name);
      for (TiXmlElement* part = copy.FirstChildElement(); part != nullptr;
           part = part->NextSiblingElement()) {
        if (part->ValueStr() != "visual" && part->ValueStr() != "collision") continue;
        Prefix(part->FirstChildElement("material"), "name", prefix);
        TiXmlElement* geometry = part->FirstChildElement("geometry");
        TiXmlElement* mesh = geometry != nullptr ? geometry->FirstChildElement("mesh") : nullptr;
        if (mesh != nullptr && mesh->Attribute("filename") != nullptr) {
          mesh->SetAttribute("filename", MeshUri(Attribute(*mesh, "filename"), folder));
        }
      }
    } else if (tag == "joint") {
      Prefix(copy.FirstChildElement("parent"), "link", prefix);
      Prefix(copy.FirstChildElement("child"), "link", prefix);
      Prefix(copy.FirstChildElement("mimic"), "joint", prefix);
      if (const TiXmlElement* child = copy.FirstChildElement("child")) {
        children.insert(Attribute(*child, "link"));
      }
    }
    cell->InsertEndChild(copy);
  }
  std::vector<std::string> roots;
  for (const std::string& link : links) {
    if (!children.count(link)) roots.push_back(link);
  }
  std::string base = prefix + robot.robot->base_link();
  if (roots.size() != 1 || roots[0] != base) {
    std::string listed;
    for (const std::string& link : roots) listed += (listed.empty() ? "'" : ", '") + link + "'";
    throw std::runtime_error(fmt::format(
        "{}: the cell URDF attaches the robot by its base link '{}', but the URDF's root links "
        "are {}",
        path, robot.robot->base_link(), listed.empty() ? "none" : listed));
  }
  return base;
}

}  // namespace

std::string CellName(const Scene& scene, int r, const std::string& name) {
  return scene.robots.at(r).name + "_" + name;
}

std::string CellTcpLink(const Scene& scene, int r) { return CellName(scene, r, "tcp"); }

std::string CellUrdf(const Scene& scene, const PlanResult& plan) {
  if (plan.placement.base_xy.size() != scene.robots.size()) {
    throw std::invalid_argument(
        fmt::format("plan: placement has {} base positions for the scene's {} robots",
                    plan.placement.base_xy.size(), scene.robots.size()));
  }
  TiXmlDocument document;
  document.InsertEndChild(TiXmlDeclaration("1.0", "utf-8", ""));
  // "--" may not appear in an XML comment.
  std::string scene_name = scene.name;
  for (std::size_t at = scene_name.find("--"); at != std::string::npos;
       at = scene_name.find("--")) {
    scene_name.replace(at, 2, "- -");
  }
  const std::string comment = fmt::format(
      " The planned cell of scene '{}' (roboplace export): each robot's URDF at its planned "
      "base, its links and joints prefixed with its name; tools, TCP frames and the environment "
      "as fixed links. ",
      scene_name);
  document.InsertEndChild(TiXmlComment(comment.c_str()));
  TiXmlElement cell("robot");
  cell.SetAttribute("name", scene.name.empty() ? std::string("cell") : scene.name);
  CellNames names;
  TiXmlElement world("link");
  world.SetAttribute("name", kWorldLink);
  names.Claim("link", kWorldLink, "the cell");
  cell.InsertEndChild(world);

  for (int r = 0; r < static_cast<int>(scene.robots.size()); ++r) {
    const SceneRobot& scene_robot = scene.robots[r];
    if (!scene_robot.robot) {
      throw std::invalid_argument("scene: robot '" + scene_robot.name + "' has no loaded model");
    }
    const Robot& robot = *scene_robot.robot;
    const std::string owner = fmt::format("robot '{}' (the cell)", scene_robot.name);
    const std::string base = AppendRobot(scene, r, &cell, &names);
    const std::string mount = "world_to_" + scene_robot.name;
    names.Claim("joint", mount, owner);
    cell.InsertEndChild(FixedJoint(mount, kWorldLink, base, BasePose(scene, plan.placement, r)));

    const std::string tip = CellName(scene, r, robot.tip_link());
    if (!scene_robot.tool_path.empty()) {
      const std::string tool_link = CellName(scene, r, "tool");
      names.Claim("link", tool_link, owner);
      names.Claim("joint", tool_link + "_mount", owner);
      TiXmlElement link("link");
      link.SetAttribute("name", tool_link);
      for (const PlacedShape& placed : robot.tool().geometry) AddShapes(&link, placed);
      cell.InsertEndChild(link);
      cell.InsertEndChild(FixedJoint(tool_link + "_mount", tip, tool_link, Isometry3::Identity()));
    }
    const std::string tcp = CellTcpLink(scene, r);
    names.Claim("link", tcp, owner);
    names.Claim("joint", tcp + "_frame", owner);
    TiXmlElement tcp_link("link");
    tcp_link.SetAttribute("name", tcp);
    cell.InsertEndChild(tcp_link);
    cell.InsertEndChild(FixedJoint(tcp + "_frame", tip, tcp, robot.tool().X_FT));
  }

  for (const EnvironmentObject& object : scene.environment) {
    const std::string owner = fmt::format("environment object '{}'", object.name);
    names.Claim("link", object.name, owner);
    names.Claim("joint", "world_to_" + object.name, owner);
    TiXmlElement link("link");
    link.SetAttribute("name", object.name);
    PlacedShape placed = object.shape;
    placed.X_LS = Isometry3::Identity();
    AddShapes(&link, placed, object.mesh_file.empty() ? "" : "file://" + object.mesh_file,
              object.mesh_scale);
    cell.InsertEndChild(link);
    cell.InsertEndChild(
        FixedJoint("world_to_" + object.name, kWorldLink, object.name, object.shape.X_LS));
  }
  document.InsertEndChild(cell);

  TiXmlPrinter printer;
  printer.SetIndent("  ");
  document.Accept(&printer);
  return printer.Str();
}

}  // namespace roboplace::planner
