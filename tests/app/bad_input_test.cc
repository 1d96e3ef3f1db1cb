// Every file of the bad-input corpus (tests/bad_inputs/) through the command that reads it: plan,
// sweep, check, report, robot info and REPL scripts. Each run must end with exit code 2 (never a
// signal or a sanitizer report), name the file and the offending element and value on stderr,
// create no output file and leave a pre-existing output byte-identical. A last group scans the
// outputs of valid runs at the numerical edges (singular targets, bases exactly on the bounds,
// weights at the simplex corners) for NaN and infinity.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "test_support.h"

namespace roboplace::app {
namespace {
namespace fs = std::filesystem;
using roboplace::testing::MakeTempDir;
using roboplace::testing::ReadFile;
using roboplace::testing::RunRoboplace;
using roboplace::testing::SourcePath;
using roboplace::testing::WriteFile;
using ::testing::HasSubstr;
using ::testing::Not;

// Command templates: {file} is the corpus file, {in} tests/bad_inputs, {data} data/, {out} a
// fresh folder that must stay as it was.
constexpr const char* kPlan = "plan {file} -o {out}/plan.json --report {out}/report.html";
constexpr const char* kSweep = "sweep {file} --k-step 0.5 --jobs 1 -o {out}/sweep.csv";
constexpr const char* kCheck = "check {in}/scenes/valid_base.yaml {file}";
constexpr const char* kReport =
    "report {file} --scene {in}/scenes/valid_base.yaml -o {out}/report.html";
constexpr const char* kRobotInfo = "robot info {file}";
constexpr const char* kToolInfo = "robot info {data}/robots/ur5.urdf --tool {file}";
constexpr const char* kRepl = "repl --no-scene";  // {file} is the script, fed on stdin.

struct BadInput {
  const char* file;                   ///< Relative to tests/bad_inputs.
  const char* command;                ///< One of the templates above.
  std::vector<std::string> messages;  ///< Each must appear on stderr (besides the file name).
};

const std::vector<BadInput>& Corpus() {
  static const std::vector<BadInput> corpus = {
      // Scenes: syntax, types, keys.
      {"scenes/empty.yaml", kPlan, {"empty scene file"}},
      {"scenes/only_comment.yaml", kPlan, {"empty scene file"}},
      {"scenes/binary_garbage.yaml", kPlan, {"not valid UTF-8"}},
      {"scenes/nul_byte.yaml", kPlan, {"line 7"}},
      {"scenes/not_a_map.yaml", kPlan, {"expected a map of keys, got a list of 2"}},
      {"scenes/scalar.yaml", kPlan, {"expected a map of keys, got 'just some words'"}},
      {"scenes/yaml_syntax_error.yaml", kPlan, {"line 16", "YAML syntax error"}},
      {"scenes/tab_indent.yaml", kPlan, {"line 7, column 1", "tab"}},
      {"scenes/deep_nesting.yaml", kPlan, {"YAML syntax error"}},
      {"scenes/anchor_bomb.yaml", kPlan, {"a0: unknown key 'a0'"}},
      {"scenes/unknown_top_key.yaml", kPlan, {"wieghts: unknown key 'wieghts'"}},
      {"scenes/unknown_robot_key.yaml", kPlan, {"robots[0].colour: unknown key 'colour'"}},
      {"scenes/unknown_option.yaml", kPlan, {"options.startz: unknown key 'startz'"}},
      {"scenes/duplicate_key.yaml", kPlan, {"trajectories[0]: duplicate key 'name'"}},
      {"scenes/missing_trajectories.yaml", kPlan, {"missing key 'trajectories'"}},
      {"scenes/empty_trajectories.yaml", kPlan, {"trajectories: at least one trajectory"}},
      {"scenes/trajectories_not_list.yaml", kPlan, {"trajectories: expected a list, got '5'"}},
      {"scenes/robots_not_list.yaml", kPlan, {"robots: expected a list, got a map"}},
      {"scenes/string_number.yaml", kPlan, {"robots[0].base.z: not a number: 'high'"}},
      {"scenes/number_as_list.yaml", kPlan, {"robots[0].base.z: expected a number, got a list"}},
      {"scenes/entry_two_numbers.yaml", kPlan, {"trajectories[0].entry: expected a list of 3"}},
      {"scenes/entry_is_map.yaml",
       kPlan,
       {"trajectories[0].entry: expected a list of 3 numbers, got a map"}},
      {"scenes/wrong_role.yaml", kPlan, {"robots[0].role", "'surgeon'"}},
      {"scenes/posture_unknown.yaml", kPlan, {"robots[0].posture", "'sideways'"}},
      {"scenes/solver_unknown.yaml", kPlan, {"options.solver", "'simplex'"}},
      {"scenes/starts_fraction.yaml", kPlan, {"options.starts: not an integer: '1.5'"}},
      {"scenes/starts_huge.yaml", kPlan, {"options.starts", "99999999999999999999"}},
      {"scenes/starts_zero.yaml", kPlan, {"options.starts: must be in [1, 100000], got 0"}},
      {"scenes/seed_negative.yaml", kPlan, {"options.seed", "got -1"}},
      {"scenes/threads_too_many.yaml", kPlan, {"options.threads", "got 100000"}},
      // Scenes: numbers.
      {"scenes/nan_entry.yaml", kPlan, {"trajectories[0].entry[0]: not a finite number: '.nan'"}},
      {"scenes/nan_text_entry.yaml", kPlan, {"trajectories[0].entry[0]", "'nan'"}},
      {"scenes/inf_target.yaml", kPlan, {"trajectories[0].target[1]: not a finite number: '.inf'"}},
      {"scenes/overflow_number.yaml", kPlan, {"trajectories[0].target[2]", "'1e999'"}},
      {"scenes/nan_patient_rpy.yaml", kPlan, {"patient.X_WP.rpy_deg[1]", "'.NaN'"}},
      {"scenes/huge_entry.yaml", kPlan, {"trajectories[0].entry[0]: out of range", "1.0e+300"}},
      {"scenes/huge_base_z.yaml", kPlan, {"robots[0].base.z: out of range", "1.0e+12"}},
      {"scenes/huge_yaw.yaml", kPlan, {"robots[0].base.yaw_deg: out of range", "1.0e+300"}},
      {"scenes/huge_patient.yaml", kPlan, {"patient.X_WP.xyz[1]: out of range", "1.0e+200"}},
      {"scenes/huge_bounds.yaml", kPlan, {"robots[0].bounds.x[0]: out of range", "-1.0e+300"}},
      {"scenes/weights_nan.yaml", kPlan, {"weights.k2: not a finite number: '.nan'"}},
      {"scenes/weights_negative.yaml", kPlan, {"weights.k1: must not be negative, got -0.1"}},
      {"scenes/weights_all_zero.yaml", kPlan, {"weights: k1, k2, k3 are all zero"}},
      {"scenes/negative_sphere_radius.yaml",
       kPlan,
       {"environment[0].sphere.radius: must be positive, got -0.09"}},
      {"scenes/negative_box_size.yaml",
       kPlan,
       {"environment[0].box.size[1]: must be positive, got -0.1"}},
      {"scenes/verification_step_zero.yaml", kPlan, {"verification.step: must be positive, got 0"}},
      {"scenes/verification_step_negative.yaml",
       kPlan,
       {"verification.step: must be positive, got -0.001"}},
      {"scenes/robustness_samples_negative.yaml",
       kPlan,
       {"verification.robustness_samples", "got -4"}},
      {"scenes/bounds_inverted.yaml",
       kPlan,
       {"robots[0].bounds.x: min must be below max, got [0.6, -0.9]"}},
      {"scenes/bounds_empty_region.yaml",
       kPlan,
       {"robots[0].bounds.x: min must be below max, got [0.5, 0.5]"}},
      {"scenes/start_outside_bounds.yaml", kPlan, {"robots[0].start: (5, -0.8) lies outside"}},
      {"scenes/start_missing_y.yaml", kPlan, {"robots[0].start: needs both x and y"}},
      // Scenes: consistency.
      {"scenes/zero_length_trajectory.yaml", kPlan, {"trajectories[0] (T1): entry equals target"}},
      {"scenes/almost_zero_length_trajectory.yaml",
       kPlan,
       {"trajectories[0] (T1): entry equals target"}},
      {"scenes/duplicate_trajectory_names.yaml",
       kPlan,
       {"trajectories[1] (T1): duplicate trajectory name 'T1'"}},
      {"scenes/duplicate_robot_names.yaml",
       kPlan,
       {"robots[1].name: duplicate robot name 'guide'"}},
      {"scenes/robot_name_with_slash.yaml",
       kPlan,
       {"robots[0].name: must not contain '/', got 'guide/left'"}},
      {"scenes/environment_name_is_robot.yaml",
       kPlan,
       {"environment[0].name: 'guide' is also a robot name"}},
      {"scenes/environment_two_shapes.yaml", kPlan, {"environment[0]: holds two shapes"}},
      {"scenes/environment_missing_mesh.yaml",
       kPlan,
       {"environment[0].mesh.file: file not found", "no_such_mesh.stl"}},
      {"scenes/environment_bad_mesh.yaml",
       kPlan,
       {"environment[0].mesh.file: cannot load mesh", "not_a_mesh.stl"}},
      {"scenes/contact_unknown_robot.yaml",
       kPlan,
       {"allowed_contacts[0][0]: unknown robot 'nobody'"}},
      {"scenes/contact_unknown_link.yaml",
       kPlan,
       {"allowed_contacts[0][0]: robot 'guide' has no link 'elbow'"}},
      {"scenes/contact_not_pair.yaml",
       kPlan,
       {"allowed_contacts[0]: expected a pair [A, B], got a list of 3"}},
      {"scenes/non_utf8_robot_name.yaml",
       kPlan,
       {"line 4, column 17", "not valid UTF-8 (byte 0xFF)"}},
      {"scenes/non_utf8_trajectory_name.yaml", kPlan, {"line 13", "not valid UTF-8 (byte 0xE9)"}},
      // Scenes: the files they name.
      {"scenes/missing_urdf_file.yaml",
       kPlan,
       {"robots[0].urdf: file not found", "does_not_exist.urdf"}},
      {"scenes/urdf_is_folder.yaml", kPlan, {"robots[0].urdf: is a folder"}},
      {"scenes/urdf_empty_name.yaml",
       kPlan,
       {"robots[0].urdf: expected a non-empty string, got ''"}},
      {"scenes/missing_tool_file.yaml",
       kPlan,
       {"robots[0].tool: file not found", "does_not_exist.yaml"}},
      {"scenes/urdf_cyclic.yaml",
       kPlan,
       {"robots[0]: cannot load robot 'guide'", "cyclic.urdf", "the joints form a cycle"}},
      {"scenes/urdf_disconnected.yaml",
       kPlan,
       {"robots[0]", "disconnected.urdf", "Two root links"}},
      {"scenes/urdf_five_dof.yaml", kPlan, {"robots[0]", "five_dof.urdf", "has 5 revolute joints"}},
      {"scenes/urdf_seven_dof.yaml",
       kPlan,
       {"robots[0]", "seven_dof.urdf", "has 7 revolute joints"}},
      {"scenes/urdf_prismatic.yaml", kPlan, {"robots[0]", "joint 'joint_3' is prismatic"}},
      {"scenes/urdf_revolute_without_limit.yaml",
       kPlan,
       {"robots[0]", "joint 'joint_4' is revolute but has no <limit>"}},
      {"scenes/urdf_mesh_escapes_package.yaml", kPlan, {"robots[0]", "escapes its package folder"}},
      {"scenes/urdf_missing_collision_mesh.yaml",
       kPlan,
       {"robots[0]", "collision mesh not found", "link_2_does_not_exist.stl"}},
      {"scenes/urdf_binary_garbage.yaml",
       kPlan,
       {"robots[0]", "binary_garbage.urdf", "not valid UTF-8"}},
      {"scenes/urdf_nan_origin.yaml",
       kPlan,
       {"robots[0]", "joint 'joint_3' origin xyz: not a finite number: 'nan'"}},
      {"scenes/urdf_huge_origin.yaml",
       kPlan,
       {"robots[0]", "joint 'joint_2' origin xyz: out of range", "'1e300'"}},
      {"scenes/urdf_non_utf8_link_name.yaml",
       kPlan,
       {"robots[0]", "non_utf8_link_name.urdf", "not valid UTF-8"}},
      {"scenes/tool_nan_tcp.yaml",
       kPlan,
       {"robots[0]", "nan_tcp.yaml: tcp.xyz[1]: not a finite number: '.nan'"}},
      {"scenes/tool_huge_tcp.yaml",
       kPlan,
       {"robots[0]", "huge_tcp.yaml: tcp.xyz[2]: out of range", "1.0e+300"}},
      {"scenes/tool_negative_radius.yaml",
       kPlan,
       {"negative_radius.yaml: geometry[0].cylinder.radius: must be positive, got -0.01"}},
      {"scenes/tool_unknown_key.yaml", kPlan, {"unknown_key.yaml: colour: unknown key 'colour'"}},
      {"scenes/tool_binary_garbage.yaml", kPlan, {"tools/binary_garbage.yaml", "not valid UTF-8"}},
      {"scenes/tool_empty.yaml", kPlan, {"tools/empty.yaml: empty tool file"}},
      {"scenes/tool_non_utf8_name.yaml",
       kPlan,
       {"non_utf8_name.yaml: line 1", "not valid UTF-8 (byte 0xFF)"}},
      {"scenes/does_not_exist.yaml", kPlan, {"scene file not found"}},
      // The same reader behind sweep.
      {"scenes/nan_entry.yaml", kSweep, {"trajectories[0].entry[0]: not a finite number: '.nan'"}},
      {"scenes/huge_base_z.yaml", kSweep, {"robots[0].base.z: out of range"}},
      {"scenes/urdf_five_dof.yaml", kSweep, {"has 5 revolute joints"}},
      {"scenes/binary_garbage.yaml", kSweep, {"not valid UTF-8"}},
      // URDFs.
      {"urdf/empty.urdf", kRobotInfo, {"malformed XML"}},
      {"urdf/whitespace_only.urdf", kRobotInfo, {"malformed XML"}},
      {"urdf/not_xml.urdf", kRobotInfo, {"malformed XML"}},
      {"urdf/binary_garbage.urdf", kRobotInfo, {"line 1", "not valid UTF-8"}},
      {"urdf/nul_byte.urdf", kRobotInfo, {"malformed XML at line 5"}},
      {"urdf/truncated.urdf", kRobotInfo, {"malformed XML"}},
      {"urdf/unclosed_tag.urdf", kRobotInfo, {"malformed XML at line 18"}},
      {"urdf/wrong_root.urdf", kRobotInfo, {"root element is <robt>, expected <robot>"}},
      {"urdf/non_utf8_link_name.urdf",
       kRobotInfo,
       {"line 6, column 20", "not valid UTF-8 (byte 0xFF)"}},
      {"urdf/cyclic.urdf",
       kRobotInfo,
       {"the joints form a cycle: link_0 -> link_6 -> link_5 -> link_4 -> link_3 -> link_2 -> "
        "link_1 -> link_0"}},
      {"urdf/two_parents.urdf",
       kRobotInfo,
       {"link 'link_4' is the child of two joints ('joint_4' and 'joint_extra')"}},
      {"urdf/disconnected.urdf",
       kRobotInfo,
       {"Two root links found: [floating_part] and [link_0]"}},
      {"urdf/unknown_parent.urdf",
       kRobotInfo,
       {"parent link [no_such_link] of joint [joint_orphan] not found"}},
      {"urdf/duplicate_link.urdf", kRobotInfo, {"link 'link_3' is not unique"}},
      {"urdf/duplicate_joint.urdf", kRobotInfo, {"joint 'joint_2' is not unique"}},
      {"urdf/two_leaves.urdf", kRobotInfo, {"several leaf links below 'link_0' (side_a, side_b)"}},
      {"urdf/no_joints.urdf", kRobotInfo, {"no link below 'base_link' that a joint moves"}},
      {"urdf/five_dof.urdf",
       kRobotInfo,
       {"has 5 revolute joints (joint_1, joint_2, joint_3, joint_4, joint_5)"}},
      {"urdf/seven_dof.urdf", kRobotInfo, {"has 7 revolute joints", "joint_7"}},
      {"urdf/prismatic.urdf", kRobotInfo, {"joint 'joint_3' is prismatic"}},
      {"urdf/floating.urdf", kRobotInfo, {"joint 'joint_2' is floating"}},
      {"urdf/revolute_without_limit.urdf",
       kRobotInfo,
       {"joint 'joint_4' is revolute but has no <limit> element"}},
      {"urdf/revolute_zero_limits.urdf",
       kRobotInfo,
       {"joint 'joint_2' is revolute but has no position limits"}},
      {"urdf/limits_inverted.urdf",
       kRobotInfo,
       {"joint 'joint_5': lower limit 2 is not below upper limit -2"}},
      {"urdf/nan_origin.urdf",
       kRobotInfo,
       {"joint 'joint_3' origin xyz: not a finite number: 'nan'"}},
      {"urdf/inf_rpy.urdf", kRobotInfo, {"joint 'joint_2' origin rpy: not a finite number: 'inf'"}},
      {"urdf/overflow_origin.urdf",
       kRobotInfo,
       {"joint 'joint_2' origin xyz: not a finite number: '1e999'"}},
      {"urdf/huge_origin.urdf",
       kRobotInfo,
       {"joint 'joint_2' origin xyz: out of range", "'1e300'"}},
      {"urdf/origin_two_numbers.urdf",
       kRobotInfo,
       {"joint 'joint_4' origin xyz: expected 3 numbers, got 2"}},
      {"urdf/zero_axis.urdf", kRobotInfo, {"joint 'joint_6': axis xyz is zero"}},
      {"urdf/text_axis.urdf", kRobotInfo, {"joint 'joint_1' axis xyz: not a number: 'up'"}},
      {"urdf/nan_velocity.urdf",
       kRobotInfo,
       {"joint 'joint_1' limit velocity: not a finite number: 'nan'"}},
      {"urdf/negative_velocity.urdf",
       kRobotInfo,
       {"joint 'joint_1': velocity limit must be finite and >= 0, got -1"}},
      {"urdf/negative_box.urdf",
       kRobotInfo,
       {"link 'link_2': collision[0]: box size x must be positive, got -0.05"}},
      {"urdf/zero_radius.urdf",
       kRobotInfo,
       {"link 'link_3': collision[0]: cylinder radius must be positive, got 0"}},
      {"urdf/mesh_escapes_package.urdf",
       kRobotInfo,
       {"link 'link_2': collision[0]", "escapes its package folder 'arm_support'"}},
      {"urdf/mesh_absolute_package.urdf",
       kRobotInfo,
       {"package://arm_support//etc/passwd", "escapes its package folder"}},
      {"urdf/mesh_package_without_path.urdf", kRobotInfo, {"expected package://PACKAGE/PATH"}},
      {"urdf/missing_collision_mesh.urdf",
       kRobotInfo,
       {"link 'link_2': collision[0]: collision mesh not found: meshes/link_2_does_not_exist.stl"}},
      {"urdf/mesh_not_a_mesh.urdf", kRobotInfo, {"cannot load collision mesh 'not_a_mesh.stl'"}},
      {"urdf/mesh_is_folder.urdf",
       kRobotInfo,
       {"link 'link_2': collision[0]: collision mesh not found"}},
      {"urdf/does_not_exist.urdf", kRobotInfo, {"URDF file not found"}},
      // Tools.
      {"tools/empty.yaml", kToolInfo, {"empty tool file"}},
      {"tools/binary_garbage.yaml", kToolInfo, {"not valid UTF-8"}},
      {"tools/non_utf8_name.yaml", kToolInfo, {"line 1, column 13: not valid UTF-8 (byte 0xFF)"}},
      {"tools/not_a_map.yaml", kToolInfo, {"expected a map of keys, got a list of 2"}},
      {"tools/syntax_error.yaml", kToolInfo, {"line 3, column 1: YAML syntax error"}},
      {"tools/missing_tcp.yaml", kToolInfo, {"missing key 'tcp'"}},
      {"tools/nan_tcp.yaml", kToolInfo, {"tcp.xyz[1]: not a finite number: '.nan'"}},
      {"tools/inf_rpy.yaml", kToolInfo, {"tcp.rpy_deg[2]: not a finite number: '-.inf'"}},
      {"tools/huge_tcp.yaml", kToolInfo, {"tcp.xyz[2]: out of range", "1.0e+300"}},
      {"tools/tcp_wrong_length.yaml",
       kToolInfo,
       {"tcp.xyz: expected a list of 3 numbers, got a list of 2"}},
      {"tools/negative_radius.yaml",
       kToolInfo,
       {"geometry[0].cylinder.radius: must be positive, got -0.01"}},
      {"tools/zero_box.yaml", kToolInfo, {"geometry[0].box.size[1]: must be positive, got 0"}},
      {"tools/string_radius.yaml", kToolInfo, {"geometry[0].sphere.radius: not a number: 'wide'"}},
      {"tools/two_shapes.yaml", kToolInfo, {"geometry[0]: holds two shapes"}},
      {"tools/geometry_not_list.yaml", kToolInfo, {"geometry: expected a list, got a map"}},
      {"tools/unknown_key.yaml", kToolInfo, {"unknown key 'colour'"}},
      {"tools/does_not_exist.yaml", kToolInfo, {"tool file not found"}},
      // Plans, through check and report.
      {"plans/empty.json", kCheck, {"not valid JSON"}},
      {"plans/truncated.json", kCheck, {"not valid JSON", "line 170"}},
      {"plans/truncated.json", kReport, {"not valid JSON", "line 170"}},
      {"plans/binary_garbage.json", kReport, {"not valid JSON"}},
      {"plans/trailing_garbage.json", kCheck, {"not valid JSON"}},
      {"plans/nan_literal.json", kCheck, {"not valid JSON", "line 3"}},
      {"plans/non_utf8_string.json", kReport, {"not valid JSON", "UTF-8"}},
      {"plans/not_object.json", kCheck, {"expected a JSON object"}},
      {"plans/status_unknown.json",
       kCheck,
       {"status: expected 'feasible' or 'infeasible', got 'maybe'"}},
      {"plans/status_number.json", kReport, {"status: expected a string, got 1"}},
      {"plans/robots_missing.json", kCheck, {"missing key 'robots'"}},
      {"plans/robots_not_list.json", kCheck, {"robots: expected a list"}},
      {"plans/robot_count_mismatch.json",
       kReport,
       {"robots: the plan has 2 robots, the scene 'bad-input base' has 1"}},
      {"plans/robot_name_mismatch.json", kCheck, {"robots[0].name: 'intruder' does not match"}},
      {"plans/xyz_string.json", kCheck, {"robots[0].X_WB.xyz[0]: expected a number, got \"0.1\""}},
      {"plans/xyz_null.json", kReport, {"robots[0].X_WB.xyz: not finite"}},
      {"plans/xyz_two_numbers.json", kCheck, {"robots[0].X_WB.xyz: expected 3 numbers, got 2"}},
      {"plans/xyz_huge.json", kCheck, {"robots[0].X_WB.xyz: out of range"}},
      {"plans/xyz_huge.json", kReport, {"robots[0].X_WB.xyz: out of range"}},
      {"plans/roll_string.json", kCheck, {"robots[0].roll_deg: expected a number, got \"east\""}},
      {"plans/roll_null.json", kCheck, {"robots[0].roll_deg: not finite"}},
      {"plans/roll_huge.json", kReport, {"robots[0].roll_deg: not finite"}},
      {"plans/roll_two_values.json",
       kCheck,
       {"robots[0].roll_deg: expected 1 roll angle (roll mode per-robot), got 2"}},
      {"plans/cost_missing.json", kCheck, {"missing key 'cost'"}},
      {"plans/cost_q_string.json", kReport, {"cost.Q: expected a number, got \"low\""}},
      {"plans/cost_c_not_list.json", kCheck, {"cost.c: expected a list, got 3.4"}},
      {"plans/trajectory_unknown.json", kCheck, {"trajectories[0].name: no trajectory 'T99'"}},
      {"plans/trajectories_not_list.json", kCheck, {"trajectories: expected a list"}},
      {"plans/pose_robot_index_out_of_range.json",
       kCheck,
       {"trajectories[0].poses[0].robot: robot index 99 out of range"}},
      {"plans/pose_robot_index_out_of_range.json",
       kReport,
       {"trajectories[0].poses[0].robot: robot index 99 out of range"}},
      {"plans/pose_robot_negative_index.json",
       kCheck,
       {"trajectories[0].poses[0].robot: robot index -1 out of range"}},
      {"plans/pose_robot_unknown.json",
       kCheck,
       {"trajectories[0].poses[0].robot: unknown robot \"nobody\""}},
      {"plans/pose_point_unknown.json", kCheck, {"trajectories[0].poses[0].point", "'middle'"}},
      {"plans/pose_q_five.json", kCheck, {"trajectories[0].poses[0].q: expected 6 numbers, got 5"}},
      {"plans/pose_q_nan.json",
       kCheck,
       {"trajectories[0].poses[0].q[1]: must be a finite joint angle (rad), got null"}},
      {"plans/pose_q_huge.json",
       kReport,
       {"trajectories[0].poses[0].q[1]: must be a finite joint angle", "1e+300"}},
      {"plans/pose_s_huge.json", kCheck, {"trajectories[0].poses[0].s: must be in [0, 1]"}},
      {"plans/pose_branch_unknown.json",
       kCheck,
       {"trajectories[0].poses[0].branch", "\"sideways\""}},
      {"plans/solver_starts_string.json",
       kCheck,
       {"solver.starts: expected an integer, got \"many\""}},
      {"plans/solver_starts_huge.json", kReport, {"solver.starts: expected an integer, got 1e+30"}},
      {"plans/solver_history_bad.json",
       kCheck,
       {"solver.history: expected [evaluation, Q] pairs, got [1]"}},
      {"plans/verification_not_object.json", kReport, {"verification: expected an object"}},
      {"plans/verification_trajectories_bad.json",
       kReport,
       {"verification.trajectories[0].name: expected a string, got 5"}},
      {"plans/does_not_exist.json", kCheck, {"file not found"}},
      // REPL scripts (stdin); the session goes on after each error and exits with 2.
      {"repl/load_bad_scenes.txt",
       kRepl,
       {"line 3: error:", "nan_entry.yaml: trajectories[0].entry[0]: not a finite number: '.nan'",
        "line 4: error:", "binary_garbage.yaml: line 1", "line 5: error:", "has 5 revolute joints",
        "line 6: error:", "does_not_exist.yaml: scene file not found",
        "line 7: error: report: no scene loaded", "line 8: error: save: no scene loaded"}},
      {"repl/bad_values.txt",
       kRepl,
       {"line 3: error: set weights: weights must be finite and >= 0, got 'nan'",
        "line 4: error: set patient: Z: not a finite number: '1e999'",
        "line 5: error:",
        "'inf'",
        "line 6: error:",
        "robots[0].base.z: out of range",
        "line 7: error:",
        "'nan'",
        "line 8: error:",
        "line 9: error:",
        "'nan'",
        "line 10: error:",
        "entry equals target",
        "line 11: error:",
        "entry equals target",
        "line 12: error:",
        "'inf'",
        "line 13: error:",
        "nan_tcp.yaml: tcp.xyz[1]: not a finite number: '.nan'",
        "line 14: error:",
        "binary_garbage.yaml",
        "not valid UTF-8",
        "line 15: error: report: no plan"}},
      {"repl/syntax.txt",
       kRepl,
       {"line 2: error:", "line 3: error:", "line 4: error:", "line 5: error:", "'frobnicate'",
        "line 6: error:", "--starts", "line 7: error:", "--threads", "line 8: error:"}},
      {"repl/non_utf8.txt",
       kRepl,
       {"line 2: error: show robot: no robot", "line 3: error:", "not valid UTF-8",
        "line 4: error:", "line 5: error: show trajectory: no trajectory"}},
  };
  return corpus;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

std::string Expand(const std::string& text, const std::string& file, const std::string& out) {
  std::string expanded = Replace(text, "{file}", "'" + file + "'");
  expanded = Replace(expanded, "{in}", SourcePath("tests/bad_inputs"));
  expanded = Replace(expanded, "{data}", SourcePath("data"));
  return Replace(expanded, "{out}", out);
}

// The output files a command names: every {out}/NAME of the command, or of the script.
std::vector<std::string> OutputNames(const std::string& text) {
  std::vector<std::string> names;
  const std::regex pattern(R"(\{out\}/([A-Za-z0-9_.-]+))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), pattern);
       it != std::sregex_iterator(); ++it) {
    names.push_back((*it)[1]);
  }
  return names;
}

// Every file of a folder, with its bytes.
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files[entry.path().string()] = ReadFile(entry.path().string());
  }
  return files;
}

std::string CaseName(const ::testing::TestParamInfo<BadInput>& info) {
  std::string name =
      fs::path(info.param.file).parent_path().string() + "_" +
      fs::path(info.param.file).stem().string() + "_" +
      std::string(info.param.command).substr(0, std::string(info.param.command).find(' '));
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

class BadInputCorpus : public ::testing::TestWithParam<BadInput> {};

// A crash is a signal (128 + n) or a sanitizer's report (exit code 1 with its banner).
void ExpectCleanRefusal(const roboplace::testing::CommandResult& r, const BadInput& c) {
  EXPECT_EQ(r.exit_code, 2) << c.file << "\nstderr:\n" << r.err;
  EXPECT_LT(r.exit_code, 128) << "killed by signal " << r.exit_code - 128;
  EXPECT_THAT(r.err, Not(HasSubstr("Sanitizer"))) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("runtime error"))) << r.err;
  // A script comes on stdin: its lines are named instead ("line 3: error: ...").
  if (std::string(c.command) != kRepl) {
    EXPECT_THAT(r.err, HasSubstr(fs::path(c.file).filename().string())) << "stderr names no file";
  }
  for (const std::string& message : c.messages) EXPECT_THAT(r.err, HasSubstr(message));
  EXPECT_THAT(r.err, Not(HasSubstr("unknown error")));
}

TEST_P(BadInputCorpus, IsRefusedWithExitTwoAndAMessageAndNoOutput) {
  const BadInput& c = GetParam();
  const std::string file = SourcePath("tests/bad_inputs/" + std::string(c.file));
  const bool script = std::string(c.command) == kRepl;
  const std::string script_text = script ? ReadFile(file) : std::string();
  std::vector<std::string> outputs = OutputNames(c.command);
  for (const std::string& name : OutputNames(script_text)) outputs.push_back(name);

  // 1. Into an empty folder: nothing appears, not even a temporary.
  const std::string empty = MakeTempDir();
  const auto fresh = RunRoboplace(Expand(c.command, file, empty), Expand(script_text, file, empty));
  ExpectCleanRefusal(fresh, c);
  EXPECT_TRUE(Snapshot(empty).empty()) << "output created in " << empty;

  // 2. Over existing outputs: every byte stays.
  if (outputs.empty()) return;
  const std::string full = MakeTempDir();
  for (const std::string& name : outputs) {
    WriteFile(full + "/" + name, "previous " + name + " \xe2\x80\x94 must survive\n");
  }
  const auto before = Snapshot(full);
  const auto again = RunRoboplace(Expand(c.command, file, full), Expand(script_text, file, full));
  ExpectCleanRefusal(again, c);
  EXPECT_EQ(Snapshot(full), before) << "an existing output was changed or a file was added";
}

INSTANTIATE_TEST_SUITE_P(BadInputs, BadInputCorpus, ::testing::ValuesIn(Corpus()), CaseName);

// Every corpus file is used by at least one case, so that a file added without a case is noticed.
TEST(BadInputCorpusFiles, EveryFileHasACase) {
  std::set<std::string> used;
  for (const BadInput& c : Corpus()) used.insert(c.file);
  const fs::path root = SourcePath("tests/bad_inputs");
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string relative = fs::relative(entry.path(), root).generic_string();
    // Inputs of other inputs: the valid base scene and plan, the text file posing as a mesh.
    if (relative == "scenes/valid_base.yaml" || relative == "plans/valid_base.json" ||
        relative == "urdf/not_a_mesh.stl" || relative == "README.md") {
      continue;
    }
    EXPECT_TRUE(used.count(relative)) << relative << " has no case in bad_input_test.cc";
  }
}

// An output path equal to an input is refused, and the input is left as it was.
TEST(BadInputOutputs, AnOutputPathEqualToAnInputIsRefused) {
  const std::string dir = MakeTempDir();
  // A copy of the shipped data, so that a regression cannot damage the source tree.
  fs::copy(SourcePath("data"), dir + "/data", fs::copy_options::recursive);
  const std::string scene = dir + "/scene.yaml";
  std::string text = ReadFile(SourcePath("tests/bad_inputs/scenes/valid_base.yaml"));
  text = Replace(text, "../../../data/", dir + "/data/");
  WriteFile(scene, text);
  const std::string urdf = dir + "/data/robots/kuka_kr6r900sixx.urdf";
  const std::string urdf_bytes = ReadFile(urdf);
  for (const std::string& args :
       {"plan '" + scene + "' -o '" + scene + "'", "plan '" + scene + "' --report '" + scene + "'",
        "plan '" + scene + "' -o '" + urdf + "'",
        "plan '" + scene + "' -o '" + dir + "/../" + fs::path(dir).filename().string() +
            "/scene.yaml'"}) {
    const auto r = RunRoboplace(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr("refusing to overwrite an input file")) << args;
    EXPECT_EQ(ReadFile(scene), text);
    EXPECT_EQ(ReadFile(urdf), urdf_bytes);
  }
  const std::string plan = SourcePath("tests/bad_inputs/plans/valid_base.json");
  const std::string plan_bytes = ReadFile(plan);
  const auto r = RunRoboplace("report '" + plan + "' --scene '" + scene + "' -o '" + plan + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("refusing to overwrite an input file"));
  EXPECT_EQ(ReadFile(plan), plan_bytes);
}

// ---------------------------------------------------------------------------------------------
// No NaN or infinity in any output of valid runs at the numerical edges.

// "nan", "inf", "infinity" as a word of their own, any case ("Infeasible" and "info" are fine).
std::vector<std::string> NonFiniteTokens(const std::string& text) {
  static const std::regex pattern(R"((^|[^A-Za-z_])([-+]?(nan|inf|infinity))(?![A-Za-z_]))",
                                  std::regex::icase);
  std::vector<std::string> found;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), pattern);
       it != std::sregex_iterator(); ++it) {
    const size_t at = it->position(2);
    found.push_back(text.substr(at >= 30 ? at - 30 : 0, 60));
  }
  return found;
}

TEST(NonFiniteScan, TheScannerFindsTheTokensAndSparesWords) {
  EXPECT_EQ(NonFiniteTokens("Q nan").size(), 1u);
  EXPECT_EQ(NonFiniteTokens("[1, -inf]").size(), 1u);
  EXPECT_EQ(NonFiniteTokens("x=Infinity;").size(), 1u);
  EXPECT_EQ(NonFiniteTokens(">NaN<").size(), 1u);
  EXPECT_TRUE(NonFiniteTokens("infeasible, info, nanometre, Infinite, inflate, n/a").empty());
}

class NonFiniteOutputs : public ::testing::Test {
 protected:
  // A variant of the valid base scene, with its robot paths made absolute.
  std::string Scene(const std::string& name,
                    const std::vector<std::pair<std::string, std::string>>& edits) {
    std::string text = ReadFile(SourcePath("tests/bad_inputs/scenes/valid_base.yaml"));
    text = Replace(text, "../../../data/", SourcePath("data") + "/");
    for (const auto& [from, to] : edits) {
      EXPECT_NE(text.find(from), std::string::npos) << from;
      text = Replace(text, from, to);
    }
    const std::string path = dir_ + "/" + name + ".yaml";
    WriteFile(path, text);
    return path;
  }
  void ExpectFinite(const std::string& what, const std::string& text) {
    const auto tokens = NonFiniteTokens(text);
    EXPECT_TRUE(tokens.empty()) << what << ": " << tokens.size() << " token(s), first: ..."
                                << (tokens.empty() ? "" : tokens[0]) << "...";
  }
  // plan -o/--report, then check and report of the written plan: every output scanned.
  void PlanAndScan(const std::string& scene) {
    const std::string stem = fs::path(scene).stem().string();
    const std::string json = dir_ + "/" + stem + ".json", html = dir_ + "/" + stem + ".html";
    const auto plan =
        RunRoboplace("plan '" + scene + "' -o '" + json + "' --report '" + html + "'");
    ASSERT_LT(plan.exit_code, 2) << stem << "\n" << plan.err;
    ExpectFinite(stem + " plan stdout", plan.out);
    ExpectFinite(stem + " plan stderr", plan.err);
    ExpectFinite(stem + " plan JSON", ReadFile(json));
    EXPECT_EQ(ReadFile(json).find("non_finite"), std::string::npos) << stem;
    ExpectFinite(stem + " plan HTML", ReadFile(html));
    const auto check = RunRoboplace("check '" + scene + "' '" + json + "'");
    ASSERT_LT(check.exit_code, 2) << stem << "\n" << check.err;
    ExpectFinite(stem + " check stdout", check.out);
    const auto check_json = RunRoboplace("check '" + scene + "' '" + json + "' --json");
    ExpectFinite(stem + " check --json", check_json.out);
    const auto report =
        RunRoboplace("report '" + json + "' --scene '" + scene + "' -o '" + dir_ + "/r.html'");
    ASSERT_EQ(report.exit_code, 0) << stem << "\n" << report.err;
    ExpectFinite(stem + " report HTML", ReadFile(dir_ + "/r.html"));
  }
  std::string dir_ = MakeTempDir();
};

TEST_F(NonFiniteOutputs, TheValidBaseSceneAndItsPlanAreFinite) { PlanAndScan(Scene("base", {})); }

TEST_F(NonFiniteOutputs, WeightsAtTheSimplexCornersAreFinite) {
  PlanAndScan(
      Scene("k1", {{"weights: {k1: 0.1, k2: 0.6, k3: 0.3}", "weights: {k1: 1, k2: 0, k3: 0}"}}));
  PlanAndScan(
      Scene("k2", {{"weights: {k1: 0.1, k2: 0.6, k3: 0.3}", "weights: {k1: 0, k2: 1, k3: 0}"}}));
  PlanAndScan(
      Scene("k3", {{"weights: {k1: 0.1, k2: 0.6, k3: 0.3}", "weights: {k1: 0, k2: 0, k3: 1}"}}));
}

TEST_F(NonFiniteOutputs, ABaseStartingExactlyOnItsBoundsIsFinite) {
  PlanAndScan(
      Scene("corner", {{"    role: guide\n", "    role: guide\n    start: {x: 0.6, y: -0.45}\n"}}));
  PlanAndScan(Scene("tight", {{"bounds: {x: [-0.9, 0.6], y: [-1.2, -0.45]}",
                               "bounds: {x: [0.0, 0.000001], y: [-0.6, -0.599999]}"}}));
}

TEST_F(NonFiniteOutputs, UnreachableAndBoundaryTargetsAreFinite) {
  // Far outside the reach, then straight above the base (the shoulder singularity of the wrist
  // centre on axis 1), then a trajectory along the world z axis through the patient origin.
  PlanAndScan(Scene("far", {{"entry: [0.0252, 0.0177, 0.0846], target: [0.0162, 0.0090, 0.0629]",
                             "entry: [900.0, 0.0, 0.1], target: [900.0, 0.0, 0.0]"}}));
  PlanAndScan(Scene("overhead", {{"X_WP: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 15]}",
                                  "X_WP: {xyz: [0.0, -0.8, 1.60], rpy_deg: [0, 0, 0]}"},
                                 {"    bounds: {x: [-0.9, 0.6], y: [-1.2, -0.45]}",
                                  "    bounds: {x: [-0.05, 0.05], y: [-0.85, -0.75]}"},
                                 {"  - [guide/tool, head]",
                                  "  - [guide/tool, head]\n  - [guide/link_6, head]"}}));
  PlanAndScan(
      Scene("vertical", {{"entry: [0.0252, 0.0177, 0.0846], target: [0.0162, 0.0090, 0.0629]",
                          "entry: [0.0, 0.0, 0.1], target: [0.0, 0.0, 0.0]"}}));
}

TEST_F(NonFiniteOutputs, SweepCsvJsonAndReportAreFinite) {
  const std::string scene = Scene("sweep", {{"max_evaluations: 200", "max_evaluations: 60"}});
  for (const char* ext : {"csv", "json"}) {
    const std::string out = dir_ + "/sweep." + ext;
    const auto r = RunRoboplace("sweep '" + scene + "' --k-step 0.5 --jobs 1 -o '" + out +
                                "' --report '" + dir_ + "/sweep-" + ext + ".html'");
    ASSERT_LT(r.exit_code, 2) << r.err;
    ExpectFinite(std::string("sweep stdout ") + ext, r.out);
    ExpectFinite(std::string("sweep ") + ext, ReadFile(out));
    ExpectFinite(std::string("sweep report ") + ext, ReadFile(dir_ + "/sweep-" + ext + ".html"));
  }
}

TEST_F(NonFiniteOutputs, RobotInfoOfEveryShippedRobotIsFinite) {
  for (const auto& entry : fs::directory_iterator(SourcePath("data/robots"))) {
    if (entry.path().extension() != ".urdf") continue;
    const auto r = RunRoboplace("robot info '" + entry.path().string() + "'");
    ASSERT_EQ(r.exit_code, 0) << entry.path() << "\n" << r.err;
    ExpectFinite(entry.path().filename().string(), r.out);
    const auto j = RunRoboplace("robot info --json '" + entry.path().string() + "'");
    ExpectFinite(entry.path().filename().string() + " --json", j.out);
  }
}

}  // namespace
}  // namespace roboplace::app
