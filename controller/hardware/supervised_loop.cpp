#include "controller/hardware/supervised_loop.h"

#include <chrono>
#include <cmath>

#include "common/input_error.h"

namespace kart {

SupervisedLoop::SupervisedLoop(VehicleInterface& vehicle, NmpcController& controller,
                               SafetySupervisor& supervisor, double period_s)
    : vehicle_(vehicle), controller_(controller), supervisor_(supervisor), period_s_(period_s) {
  requirePositive(period_s, "supervised loop", "period_s");
}

LoopStep SupervisedLoop::step() {
  const auto begin = std::chrono::steady_clock::now();
  LoopStep out;
  out.time = vehicle_.time();
  out.verdict = supervisor_.offer(vehicle_.read());
  std::optional<Command> requested;
  SolveOutcome solve = SolveOutcome::kNotRun;
  out.observation = supervisor_.fresh(out.time);
  if (out.observation) {
    out.nmpc = controller_.step(*out.observation);
    requested = out.nmpc->command;
    const CommandSource source = out.nmpc->source;
    // A failed solve, or the controller's own safe stop (latched after its failures).
    out.solver_failed = source == CommandSource::kSafeStop ||
                        (source == CommandSource::kFallback && out.nmpc->solve_status.has_value());
    solve = out.solver_failed ? SolveOutcome::kFailed : SolveOutcome::kSucceeded;
  }
  out.sent = supervisor_.command(out.time, requested, solve);
  out.reason = supervisor_.lastReason();
  // The controller's next initial state holds the commands really in force.
  controller_.takeOver(out.sent);
  vehicle_.send(out.sent);
  out.latency_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  controller_.prepare();  // the next step's preparation, with the command out
  out.compute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  out.deadline_missed = out.compute_s > period_s_;
  if (out.deadline_missed) ++deadline_misses_;
  return out;
}

void runOnTicks(VehicleInterface& vehicle, double period_s, std::optional<double>* last_tick,
                double end, const std::function<void()>& step) {
  // The first tick not before now, and after the last one stepped at.
  const auto tick_at_or_after = [&](double t) { return std::ceil(t / period_s - 1e-9) * period_s; };
  double tick = tick_at_or_after(vehicle.time());
  if (*last_tick) tick = std::max(tick, **last_tick + period_s);
  while (tick <= end + 1e-9) {
    vehicle.waitUntil(tick);
    step();
    *last_tick = tick;
    tick = std::max(tick + period_s, tick_at_or_after(vehicle.time()));
  }
}

void SupervisedLoop::run(double end, const std::function<void(const LoopStep&)>& on_step) {
  runOnTicks(vehicle_, period_s_, &last_tick_, end, [&] {
    const LoopStep s = step();
    if (on_step) on_step(s);
  });
}

}  // namespace kart
