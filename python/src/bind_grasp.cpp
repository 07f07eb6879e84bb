// fvg_hand + fvg_grasp: hands, PCL normals, the local grasp planner, grasp quality (CEI, EEGI, the
// outer triangle, Ferrari-Canny epsilon, force closure), global search, finger trajectories.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.h"
#include "convert.h"
#include "fvg/grasp/global_search.h"
#include "fvg/grasp/grasp_json.h"
#include "fvg/grasp/normals.h"
#include "fvg/grasp/planner.h"
#include "fvg/grasp/quality.h"
#include "fvg/grasp/synthetic.h"
#include "fvg/grasp/trajectory.h"
#include "fvg/hand/hand.h"
#include "fvg/hand/kinematics.h"

namespace fvg::python {
namespace {

using SnapshotPtr = std::shared_ptr<SurfaceSnapshot>;

// The planner reads the snapshot of its last initialize()/update() until the next call: the
// wrapper keeps that snapshot alive.
struct Planner {
  Planner(HandModel hand, LocalPlannerOptions options) : planner(std::move(hand), std::move(options)) {}
  LocalGraspPlanner planner;
  SnapshotPtr current;
};

}  // namespace

void BindGrasp(py::module_& m) {
  py::class_<FingerModel>(m, "FingerModel", "A serial chain of revolute joints ending in a point fingertip.")
      .def_readonly("name", &FingerModel::name)
      .def_readonly("palm_from_base", &FingerModel::palm_from_base)
      .def_readonly("tip", &FingerModel::tip)
      .def_readonly("rest", &FingerModel::rest)
      .def("dof", &FingerModel::dof)
      .def("link_lengths", &FingerModel::LinkLengths)
      .def("reach", &FingerModel::Reach);
  auto hand = py::class_<HandModel>(m, "HandModel", "A multi-finger hand (docs/hand.md).");
  hand.def_readonly("name", &HandModel::name)
      .def_readonly("palm_radius", &HandModel::palm_radius)
      .def_readonly("fingers", &HandModel::fingers)
      .def("finger_count", &HandModel::finger_count)
      .def("total_dof", &HandModel::total_dof)
      .def("to_json", [](const HandModel& hand) { return JsonToPython(HandModelToJson(hand)); });
  AddCheck(hand, "hand: ");
  m.def("read_hand_model", &ReadHandModel, py::arg("path"), "Reads a hand file (JSON; docs/hand.md).");
  m.def(
      "parse_hand_model", [](const py::dict& json, const std::string& where) { return ParseHandModel(PythonToJson(json), where); },
      py::arg("json"), py::arg("where") = "hand", "A hand from its JSON description as a dict.");
  m.def("make_trifinger_hand", &MakeTriFingerHand, "The default TriFinger-like hand (datasets/hands/trifinger.json).");
  m.def("make_symmetric_hand", &MakeSymmetricHand, py::arg("finger_count"));

  auto clik = OptionsClass<ClikOptions>(m, "ClikOptions", "CLIK inverse kinematics (transpose of the Jacobian).");
  clik.def_readwrite("gain", &ClikOptions::gain)
      .def_readwrite("adaptive_step", &ClikOptions::adaptive_step)
      .def_readwrite("max_iterations", &ClikOptions::max_iterations)
      .def_readwrite("tolerance", &ClikOptions::tolerance)
      .def_readwrite("max_step", &ClikOptions::max_step);
  auto palm = OptionsClass<PalmSearchOptions>(m, "PalmSearchOptions");
  palm.def_readwrite("min_height", &PalmSearchOptions::min_height)
      .def_readwrite("max_height", &PalmSearchOptions::max_height)
      .def_readwrite("height_step", &PalmSearchOptions::height_step);
  py::class_<PalmSearchResult>(m, "PalmSearchResult")
      .def_readonly("found", &PalmSearchResult::found)
      .def_readonly("world_from_palm", &PalmSearchResult::world_from_palm)
      .def_readonly("height", &PalmSearchResult::height)
      .def_readonly("worst_condition", &PalmSearchResult::worst_condition)
      .def_readonly("message", &PalmSearchResult::message);
  auto normal_options = OptionsClass<NormalEstimationOptions>(m, "NormalEstimationOptions");
  normal_options.def_readwrite("k_neighbors", &NormalEstimationOptions::k_neighbors)
      .def_readwrite("radius", &NormalEstimationOptions::radius, "> 0 selects a radius neighbourhood (metres).");
  AddCheck(normal_options, "normal estimation options: ");
  m.def(
      "estimate_outward_normals",
      [](const DoubleArray& points, const DoubleArray& outward, const NormalEstimationOptions& options) {
        const auto p = ArrayToPoints3(points, "points");
        const auto o = ArrayToPoints3(outward, "outward");
        std::vector<Eigen::Vector3d> normals;
        {
          py::gil_scoped_release release;
          normals = EstimateOutwardNormals(p, o, options);
        }
        return PointsToArray(std::move(normals));
      },
      py::arg("points"), py::arg("outward"), py::arg("options") = NormalEstimationOptions(),
      "PCL normals of (N, 3) points, each flipped to agree with its outward direction (N, 3).");

  auto wrench = OptionsClass<WrenchQualityOptions>(m, "WrenchQualityOptions");
  wrench.def_readwrite("friction", &WrenchQualityOptions::friction)
      .def_readwrite("cone_edges", &WrenchQualityOptions::cone_edges)
      .def_readwrite("torque_scale", &WrenchQualityOptions::torque_scale,
                     "Metres; <= 0: the largest distance from the torque origin to a contact.")
      .def_readwrite("up", &WrenchQualityOptions::up);
  AddCheck(wrench, "wrench quality options: ");
  py::class_<WrenchQuality>(m, "WrenchQuality")
      .def_readonly("force_closure", &WrenchQuality::force_closure)
      .def_readonly("epsilon_l1", &WrenchQuality::epsilon_l1)
      .def_readonly("hull_facets", &WrenchQuality::hull_facets)
      .def_readonly("torque_scale", &WrenchQuality::torque_scale, "lambda the torques were divided by (m)")
      .def_readonly("message", &WrenchQuality::message);
  py::class_<GraspGeometry>(m, "GraspGeometry", "CEI, EEGI and the outer polygon (prism) of point contacts.")
      .def_readonly("degenerate", &GraspGeometry::degenerate)
      .def_readonly("plane_normal", &GraspGeometry::plane_normal)
      .def_readonly("plane_point", &GraspGeometry::plane_point)
      .def_readonly("cei_deg", &GraspGeometry::cei_deg)
      .def_readonly("eegi_deg", &GraspGeometry::eegi_deg)
      .def_readonly("prism_bounded", &GraspGeometry::prism_bounded)
      .def_readonly("prism_area", &GraspGeometry::prism_area, "m^2")
      .def_property_readonly("prism_vertices",
                             [](py::object self) { return PointsView(self.cast<const GraspGeometry&>().prism_vertices, self); });
  m.def(
      "evaluate_grasp_geometry",
      [](const DoubleArray& positions, const DoubleArray& normals, double collinear_tolerance) {
        return EvaluateGraspGeometry(ArrayToPoints3(positions, "positions"), ArrayToPoints3(normals, "normals"),
                                     collinear_tolerance);
      },
      py::arg("positions"), py::arg("normals"), py::arg("collinear_tolerance") = 1e-6,
      "CEI, EEGI and the outer triangle of n >= 3 contacts (N, 3) with outward unit normals (N, 3).");
  m.def(
      "evaluate_wrench_quality",
      [](const DoubleArray& positions, const DoubleArray& normals, const Eigen::Vector3d& torque_origin,
         const WrenchQualityOptions& options) {
        return EvaluateWrenchQuality(ArrayToPoints3(positions, "positions"), ArrayToPoints3(normals, "normals"),
                                     torque_origin, options);
      },
      py::arg("positions"), py::arg("normals"), py::arg("torque_origin"), py::arg("options") = WrenchQualityOptions(),
      "Ferrari-Canny epsilon (L1) and force closure from friction-cone wrenches (qhull).");

  py::enum_<PlannerObjective> objective(m, "PlannerObjective");
  objective
      .value("LEXICOGRAPHIC", PlannerObjective::kLexicographic,
             "default: forces first (CEI/EEGI deviation D), then the prism: margin * a_n - D")
      .value("PAPER_AREA", PlannerObjective::kPaperArea, "the paper: the largest outer triangle")
      .value("PENALIZED", PlannerObjective::kPenalized, "area * (1 - w D)")
      .def(py::init(&ParsePlannerObjective), py::arg("name"), "From 'lexicographic', 'paper-area' or 'penalized'.");
  py::implicitly_convertible<py::str, PlannerObjective>();

  auto options = OptionsClass<LocalPlannerOptions>(m, "LocalPlannerOptions", "The local planner's criteria (docs/planner.md).");
  options.def_readwrite("objective", &LocalPlannerOptions::objective)
      .def_readwrite("lexicographic_margin", &LocalPlannerOptions::lexicographic_margin)
      .def_readwrite("penalty_weight", &LocalPlannerOptions::penalty_weight)
      .def_readwrite("max_cei_deg", &LocalPlannerOptions::max_cei_deg, "Phi_CEI")
      .def_readwrite("max_eegi_deg", &LocalPlannerOptions::max_eegi_deg, "Phi_EEGI")
      .def_readwrite("safety_distance", &LocalPlannerOptions::safety_distance)
      .def_readwrite("max_finger_condition", &LocalPlannerOptions::max_finger_condition)
      .def_readwrite("max_hand_condition", &LocalPlannerOptions::max_hand_condition)
      .def_readwrite("require_outside_approach", &LocalPlannerOptions::require_outside_approach)
      .def_readwrite("check_link_collisions", &LocalPlannerOptions::check_link_collisions)
      .def_readwrite("min_contact_height", &LocalPlannerOptions::min_contact_height)
      .def_readwrite("initial_azimuth_deg", &LocalPlannerOptions::initial_azimuth_deg)
      .def_readwrite("max_moves_per_snapshot", &LocalPlannerOptions::max_moves_per_snapshot)
      .def_readwrite("min_relative_gain", &LocalPlannerOptions::min_relative_gain)
      .def_readwrite("stop_when_all_dropped", &LocalPlannerOptions::stop_when_all_dropped)
      .def_readwrite("max_combinations_per_move", &LocalPlannerOptions::max_combinations_per_move)
      .def_readwrite("restore_feasibility", &LocalPlannerOptions::restore_feasibility)
      .def_readwrite("restore_rings", &LocalPlannerOptions::restore_rings)
      .def_readwrite("use_snapshot_normals", &LocalPlannerOptions::use_snapshot_normals)
      .def_readwrite("ik", &LocalPlannerOptions::ik)
      .def_readwrite("palm", &LocalPlannerOptions::palm)
      .def_readwrite("normals", &LocalPlannerOptions::normals)
      .def_readwrite("wrench", &LocalPlannerOptions::wrench)
      .def_static("paper", &LocalPlannerOptions::Paper, "The paper's rule exactly.");
  AddCheck(options, "planner options: ");

  py::enum_<PlannerStatus> status(m, "PlannerStatus");
  status.value("NOT_STARTED", PlannerStatus::kNotStarted)
      .value("RUNNING", PlannerStatus::kRunning)
      .value("CONVERGED", PlannerStatus::kConverged)
      .value("ALL_CANDIDATES_DROPPED", PlannerStatus::kAllCandidatesDropped)
      .value("INITIAL_GRASP_UNREACHABLE", PlannerStatus::kInitialGraspUnreachable);

  py::class_<GraspContact>(m, "GraspContact")
      .def_readonly("grid_index", &GraspContact::grid_index)
      .def_readonly("position", &GraspContact::position)
      .def_readonly("normal", &GraspContact::normal, "Outward unit normal.")
      .def_readonly("joints", &GraspContact::joints, "Finger joints reaching the contact (radians).")
      .def_readonly("finger_condition", &GraspContact::finger_condition);
  py::class_<Grasp>(m, "Grasp")
      .def_readonly("contacts", &Grasp::contacts)
      .def_readonly("geometry", &Grasp::geometry)
      .def_readonly("hand_condition", &Grasp::hand_condition)
      .def_readonly("score", &Grasp::score, "The planner's objective (the prism area for the paper's).")
      .def_readonly("acceptable", &Grasp::acceptable)
      .def_property_readonly("rejection", &Grasp::RejectionName,
                             "The first criterion it fails (a discard-count key); '' when acceptable.")
      .def_readonly("deviation", &Grasp::deviation, "D = (CEI / Phi_CEI + EEGI / Phi_EEGI) / 2")
      .def_readonly("snapshot_iteration", &Grasp::snapshot_iteration)
      .def_readonly("wrench", &Grasp::wrench)
      .def("indices", &Grasp::indices)
      .def_property_readonly("positions",
                             [](const Grasp& g) {
                               std::vector<Eigen::Vector3d> p;
                               for (const auto& c : g.contacts) p.push_back(c.position);
                               return PointsToArray(std::move(p));
                             })
      .def_property_readonly("normals", [](const Grasp& g) {
        std::vector<Eigen::Vector3d> n;
        for (const auto& c : g.contacts) n.push_back(c.normal);
        return PointsToArray(std::move(n));
      });
  py::class_<PlannerStepResult>(m, "PlannerStepResult")
      .def_readonly("snapshot_iteration", &PlannerStepResult::snapshot_iteration)
      .def_readonly("snapshot_final", &PlannerStepResult::snapshot_final)
      .def_readonly("moves", &PlannerStepResult::moves)
      .def_readonly("restorations", &PlannerStepResult::restorations)
      .def_readonly("target_changed", &PlannerStepResult::target_changed)
      .def_readonly("status", &PlannerStepResult::status)
      .def_readonly("target", &PlannerStepResult::target)
      .def_property_readonly("discarded", [](const PlannerStepResult& r) { return JsonToPython(DiscardCountsToJson(r.discarded)); })
      .def_readonly("ik_solves", &PlannerStepResult::ik_solves)
      .def_readonly("time_ms", &PlannerStepResult::time_ms);
  py::class_<PlannerResult>(m, "PlannerResult")
      .def_readonly("status", &PlannerResult::status)
      .def_readonly("message", &PlannerResult::message)
      .def_readonly("initial_grasp", &PlannerResult::initial_grasp)
      .def_readonly("grasp", &PlannerResult::grasp, "The best grasp found.")
      .def_readonly("palm", &PlannerResult::palm)
      .def_readonly("center", &PlannerResult::center)
      .def_readonly("torque_scale", &PlannerResult::torque_scale, "lambda of the reported epsilon (m)")
      .def_readonly("last_acceptable_iteration", &PlannerResult::last_acceptable_iteration)
      .def_property_readonly("discarded", [](const PlannerResult& r) { return JsonToPython(DiscardCountsToJson(r.discarded)); })
      .def_readonly("snapshots", &PlannerResult::snapshots)
      .def_readonly("moves", &PlannerResult::moves)
      .def_readonly("ik_solves", &PlannerResult::ik_solves)
      .def_readonly("step_time_ms", &PlannerResult::step_time_ms)
      .def_readonly("total_time_ms", &PlannerResult::total_time_ms)
      .def_property_readonly("target_count", [](const PlannerResult& r) { return r.targets.size(); });

  auto trajectory = OptionsClass<TrajectoryOptions>(m, "TrajectoryOptions");
  trajectory.def_readwrite("floating_distance", &TrajectoryOptions::floating_distance, "delta_f (m)")
      .def_readwrite("smoothing_half_window", &TrajectoryOptions::smoothing_half_window)
      .def_readwrite("approach_steps", &TrajectoryOptions::approach_steps);

  py::class_<Planner>(m, "LocalGraspPlanner",
                      "The paper's local planner as a stepping API: initialize(first snapshot), then update(s) "
                      "with every newer snapshot until finished().")
      .def(py::init<HandModel, LocalPlannerOptions>(), py::arg("hand"), py::arg("options") = LocalPlannerOptions())
      .def(
          "initialize",
          [](Planner& p, SnapshotPtr first) {
            p.current = first;
            py::gil_scoped_release release;
            return p.planner.Initialize(*first);
          },
          py::arg("snapshot"),
          "Initial grasp on the sphere of the first snapshot; False when no palm pose reaches it.")
      .def(
          "update",
          [](Planner& p, SnapshotPtr snapshot) {
            p.current = snapshot;
            py::gil_scoped_release release;
            return p.planner.Update(*snapshot);
          },
          py::arg("snapshot"), "Moves the target onto the snapshot and iterates to a local optimum there.")
      .def("finished", [](const Planner& p) { return p.planner.Finished(); })
      .def("status", [](const Planner& p) { return p.planner.status(); })
      .def("result", [](const Planner& p) { return p.planner.Result(); }, "A copy of the result so far.")
      .def_property_readonly("hand", [](const Planner& p) { return p.planner.hand(); })
      .def_property_readonly("options", [](const Planner& p) { return p.planner.options(); })
      .def(
          "to_json", [](const Planner& p) { return JsonToPython(PlannerResultToJson(p.planner.Result(), p.planner.hand(), p.planner.options())); },
          "The result as grasp.json holds it (a dict).")
      .def(
          "finger_trajectories",
          [](const Planner& p, const TrajectoryOptions& options) {
            return JsonToPython(
                TrajectoriesToJson(PlanFingerTrajectories(p.planner.Result(), p.planner.hand(), options), options));
          },
          py::arg("options") = TrajectoryOptions(), "Finger trajectories from the sequence of targets (a dict).");

  m.def(
      "evaluate_grasp_on_surface",
      [](const HandModel& hand, const Rigid3d& world_from_palm, const SurfaceSnapshot& surface, const DoubleArray& normals,
         const std::vector<int>& indices, const LocalPlannerOptions& options) {
        const auto n = ArrayToPoints3(normals, "normals");
        Require(n.size() == surface.positions.size(), "evaluate_grasp_on_surface: one normal per surface point is needed");
        py::gil_scoped_release release;
        return EvaluateGraspOnSurface(hand, world_from_palm, surface, n, indices, options);
      },
      py::arg("hand"), py::arg("world_from_palm"), py::arg("surface"), py::arg("normals"), py::arg("indices"),
      py::arg("options") = LocalPlannerOptions(),
      "A given grasp (indices[i]: finger i's contact among the surface's points, normals: one per point) with the "
      "planner's criteria, objective and the surface's torque scale.");

  auto global = OptionsClass<GlobalSearchOptions>(m, "GlobalSearchOptions");
  global.def_readwrite("normal_tolerance_deg", &GlobalSearchOptions::normal_tolerance_deg)
      .def_readwrite("max_combinations", &GlobalSearchOptions::max_combinations)
      .def_readwrite("max_points", &GlobalSearchOptions::max_points)
      .def_readwrite("refine_top", &GlobalSearchOptions::refine_top);
  m.def(
      "global_grasp_search",
      [](const Planner& p, const SurfaceSnapshot& surface, const GlobalSearchOptions& options) {
        GlobalSearchResult global;
        {
          py::gil_scoped_release release;
          global = GlobalGraspSearch(p.planner.hand(), p.planner.Result().palm.world_from_palm, surface,
                                     p.planner.options(), options);
        }
        return JsonToPython(GlobalSearchToJson(global, p.planner.Result().grasp, p.planner.hand(), p.planner.options()));
      },
      py::arg("planner"), py::arg("surface"), py::arg("options") = GlobalSearchOptions(),
      "Best grasp over the whole surface with the planner's criteria and palm pose, against the planner's grasp "
      "(a dict: summary, best, local_vs_global).");

  m.def(
      "make_knn_topology",
      [](const DoubleArray& points, const Eigen::Vector3d& center) {
        return std::const_pointer_cast<SurfaceTopology>(MakeKnnTopology(ArrayToPoints3(points, "points"), center));
      },
      py::arg("points"), py::arg("center"), "Rings of the 8 nearest points, for point clouds that are not a grid.");
  m.def(
      "make_compression_sequence",
      [](const SurfaceSnapshot& final_snapshot, double initial_radius, int steps) {
        std::vector<SnapshotPtr> sequence;
        for (auto& s : MakeCompressionSequence(final_snapshot, initial_radius, steps))
          sequence.push_back(std::make_shared<SurfaceSnapshot>(std::move(s)));
        return sequence;
      },
      py::arg("final_snapshot"), py::arg("initial_radius"), py::arg("steps"),
      "Snapshots imitating a compression toward a surface (what fvg-plan replays), the last one final.");
}

}  // namespace fvg::python
