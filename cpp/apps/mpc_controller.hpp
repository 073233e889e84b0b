// The vehicle-independent part of a controller: it owns the OCP solver, keeps
// the peer's latest goal, solves once per state, and never lets a failed solve
// reach the actuators (the previous plan is replayed, then the failsafe input).
// It knows nothing of LCM: inputs and outputs are the plain structs.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "landing/controller_settings.hpp"
#include "ocp_solver.hpp"
#include "plain_types.hpp"
#include "sqp_rti_solver.hpp"
#include "vehicle_step.hpp"

namespace landing {

// Consecutive failed solves answered from the previous plan before the failsafe input.
constexpr int kMaxHeldSolves = 5;

// What only the vehicle knows, for the states x of its OCP.
struct VehicleHooks {
  // The reference of the OCP's failsafe law for the state where the failsafe begins.
  std::function<std::vector<double>(const std::vector<double>& x)> failsafe_reference;
  // A controller that starts mid-run (a restart) guesses its own goal and the
  // peer's from its first state, not from the scenario's start: {goal, peer position}.
  std::function<std::pair<std::vector<double>, Vec3>(const std::vector<double>& x)> join;
};

struct StepOutcome {
  Command command;
  Status status;
  std::optional<Problem> problem;  // settings.record_problems: the problem just solved
  std::vector<double> goal;  // OCP goal (ngoal) now in force
};

// The scenario's Ipopt options apply to cold and warm solves alike (they also
// override the solver core's warm-start defaults): one source for each option.
class MpcController {
 public:
  MpcController(const landing_ocp_descriptor& ocp, const ControllerSettings& settings, Sender self, VehicleHooks hooks);

  // Vehicle code sets live parameters, stage parameters and samples here.
  OcpInstance& instance() { return solver_.instance(); }
  const ControllerSettings& settings() const { return settings_; }
  // The deck's heave is the paper's analytic wave's, known ahead (wave_map known on the paper's wave).
  bool analytic_wave() const {
    return settings_.wave_map == WaveMapKind::known && settings_.wave_model == WaveModel::paper;
  }
  double dt() const { return dt_; }  // s, the prediction step (the OCP's static block dt)
  // The tilt terms take the learned tilt field (wave_map learned, learning.model field).
  bool learned_field() const {
    return settings_.wave_map == WaveMapKind::learned && settings_.learning_model == LearningModel::field;
  }
  // kappa of the tilt field's bound exp(mu + kappa sigma) that the tilt terms take from the next solve
  // (learning.confidence until a vehicle sets another).
  void set_field_kappa(double kappa);

  // The receiver's rules for what crosses the bus (python/landing/bus/rules.py
  // describes each reason). Each rejection is counted in the status.
  //
  // The clock bounds the simulation time from above. Each accepted state sets
  // it to at least its time, and in between it runs on with the wall clock:
  // the simulation never outruns the wall clock while this controller is not
  // answering it (lockstep waits for it, or flies its lost vehicle at the wall
  // clock's pace; real time is the wall clock).
  //
  // A state (received at wall_us, us on a steady clock) must be newer than the
  // last accepted and at most bus::kMaxLeadUs after the clock. The first may
  // carry any time >= 0, so that a controller started mid-run joins there.
  bool accept_state(int64_t utime, int64_t wall_us);
  // The peer's goal: it comes from the peer, lies within the goal bounds (the
  // operating area, in the components this OCP's goal has: x, y, z for the
  // multirotor, x, y for the USV), is newer than the last accepted (by time,
  // then by sequence), and at most bus::kMaxLeadUs after the clock as of the
  // last accepted state (0 before the first; the relay sends a vehicle's goals
  // with its states).
  bool on_peer_goal(const Goal& goal);
  // A learned wave map: it has the OCP's number of support points and
  // hyperparameters (else `field`), is newer than the last (else `stale`) and
  // at most bus::kMaxLeadUs after the clock (else `future`).
  // With wave_map = learned it goes into the OCP's map blocks at once; with
  // known or none it is counted and ignored.
  bool on_wave_map(const WaveMap& map);
  // The tilt terms' samples with f_W as the wave map has it: the OCP's group
  // tilt_<wave_map> (none has no tilt terms).
  void set_tilt_samples(const std::vector<double>& times, const std::vector<double>& weights);
  // The tilt term `weight` times f_W's mean over one wave period: one sample of
  // the OCP's tilt_<wave_map>_period_mean where it has one (the learned map's
  // envelope), else N_W + 1 samples over `period` (s) (eq. (20)).
  void set_tilt_period_mean(double weight, double period, int n_w);
  // The tilt term at the prediction times t + k dt, k = 1..N, `weight` each (J_M^tilt of (24),
  // Ride the Wave); a weight of 0: no term.
  void set_tilt_over_horizon(double t, double weight);
  void count_rejected(Rejection why) { ++rejections_[static_cast<int>(why)]; }
  // The rule of a channel the simulator sends just before a state (wave maps, deck detections):
  // newer than the last accepted (`last`, which it then moves on), and at most the lead after
  // the clock. A rejection is counted.
  bool admit(int64_t utime, std::optional<int64_t>& last);
  // The peer's last accepted goal (its initial goal from the settings before any).
  const Goal& peer() const { return peer_; }
  double peer_goal_age(int64_t utime) const;  // s, -1 if none received
  // An auxiliary function of the OCP at `goal` (see OcpSolver::eval_aux).
  double eval_aux(const std::string& name, const std::vector<double>& goal, double t = 0.0) {
    return solver_.eval_aux(name, goal, t);
  }

  // The goal of the last successful solve (the initial goal before any).
  const std::vector<double>& goal() const { return goal_; }

  // Call first in each control step, before reading peer() or goal(): a
  // controller whose first state comes mid-run (a restart) takes its goal and
  // the peer's from that state instead of the scenario's start.
  void begin_step(int64_t utime, const std::vector<double>& x_init);
  // One control step for the state x_init (OCP state) measured at utime.
  StepOutcome step(int64_t utime, const std::vector<double>& x_init);

  // What every vehicle sends alike after step(): the outcome's command, status
  // and problem, and a goal message stamped with utime, this vehicle and the
  // next sequence number. The vehicle fills in the goal's position and flags.
  VehicleStep vehicle_step(int64_t utime, StepOutcome&& out);

  // A ready heartbeat before the first state arrives.
  Status ready_status(int64_t utime) const;

 private:
  bool reject(Rejection why) {
    count_rejected(why);
    return false;
  }
  std::vector<double> held_input(int64_t utime, const std::vector<double>& x_init);
  // The solve of this step: Ipopt's, or with solver = sqp_rti one real-time iteration from the
  // plan (the first from the cold guess; after a failed iteration, Ipopt's cold solve gives the
  // next plan). Sets the status's solver, return_status and preparation time.
  const SolveResult& solve(const std::vector<double>& x_init, double shift, Status& status);
  // acados's sample slots as the settings name them (rti.slots: group:samples ...).
  std::vector<RtiSlot> sample_slots() const;
  void fill_prediction(const SolveResult& r, Status& status) const;
  Problem record_problem(int64_t utime, const std::vector<double>& x_init);
  void init_wave_map();
  // The OCP's sample group of f_W as the wave map has it on this wave model, else on any wave model
  // (landing_ocp_tilt_groups, landing.ocp.definition.TiltGroup); -1 if neither.
  int tilt_group(bool period_mean) const;
  void write_wave_map(const WaveMap& map);

  ControllerSettings settings_;
  double dt_;
  Sender self_;
  VehicleHooks hooks_;
  std::optional<std::vector<double>> failsafe_reference_;  // set while the failsafe flies
  OcpSolver solver_;
  std::optional<SqpRtiSolver> rti_;  // solver = sqp_rti
  bool rti_started_ = false;  // the real-time iterations have begun (from the cold guess)
  bool rti_step_ = false;     // this step's solve is a real-time iteration
  SolveResult rti_result_;
  Goal peer_;
  bool peer_received_ = false;
  std::vector<double> goal_;
  // The last successful plan: inputs u_0..u_{N-1} from plan_utime_ on.
  std::vector<double> plan_inputs_;
  int64_t plan_utime_ = 0;
  int64_t last_utime_ = -1;
  int failures_ = 0;
  int consecutive_failures_ = 0;
  Rejections rejections_{};
  int64_t last_state_utime_ = -1;  // us
  int64_t clock_ = -1;             // us, as of clock_wall_us_ (-1 before the first state)
  int64_t clock_wall_us_ = 0;
  int64_t sequence_ = 0;
  int64_t steps_ = 0;
  int64_t peak_rss_kb_ = 0;  // as last read
  std::optional<int64_t> wave_map_utime_;  // us, of the last map accepted
  // The OCP's sample groups of the tilt term (tilt_group), found once: the wave map is the run's.
  int tilt_at_times_ = -1;
  int tilt_period_mean_ = -1;
};

}  // namespace landing
