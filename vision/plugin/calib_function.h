// VISION_CALIB_BASE(n): the KRL function of the vision plugin (vm/host_functions.h), so a cell
// program can recalibrate a base before a job:
//
//   DECL INT STATUS
//   STATUS = VISION_CALIB_BASE(1)      ; the interpreter waits here (advance-run stop)
//   IF STATUS <> 0 THEN ... ENDIF      ; BASE_DATA[1] holds the new frame when STATUS == 0
//
// * call() (tick thread) starts CalibrationService::calibrate_base(n) on a worker thread and
//   returns Pending; it never blocks. The service grabs its frames from the plugin's image
//   source (params.source, else vision.source).
// * poll() (tick thread, once per tick) returns Pending until the worker is done, then Done with
//   value = the status (CalibrationOutcome::status: 0 accepted, else 96xx, see
//   calibration_service.h) and, when accepted, writes = {{"BASE_DATA[n]", "{X ..,Y ..,...}"}}:
//   the controller assigns the frame and its data-list persistence writes $CONFIG.DAT. The
//   service runs with persistence OFF: the plugin never writes $CONFIG.DAT behind the running
//   controller (CONTRACTS.md F). A rejected calibration changes nothing.
// * A call while an earlier calibration of this function still runs (e.g. one whose program was
//   reset) returns 9620 (busy) at once, as a status, not an error stop.
// * cancel() (program reset/cancel while Pending): the worker runs to its end, its result is
//   dropped. The destructor waits for a running worker.
// * Wrong arguments (not one INT) and poll() without a pending call are Error replies with
//   number 9624.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "vision/calibration_service.h"
#include "vm/host_functions.h"

namespace krcell::vision {

class CalibBaseFunction final : public vm::HostFunction {
 public:
  /// Called on the tick thread (in poll()) with every outcome a program receives, e.g. to post
  /// the reason of a rejection to the message window.
  using Notify = std::function<void(const CalibrationOutcome&)>;

  /// The service's persistence is switched off here.
  explicit CalibBaseFunction(std::shared_ptr<CalibrationService> service, Notify notify = {});
  ~CalibBaseFunction() override;
  CalibBaseFunction(const CalibBaseFunction&) = delete;
  CalibBaseFunction& operator=(const CalibBaseFunction&) = delete;

  std::string prototype() const override { return "EXTFCT INT VISION_CALIB_BASE(INT:IN)"; }
  vm::HostReply call(const std::vector<vm::HostValue>& args) override;
  vm::HostReply poll() override;
  void cancel() noexcept override;

  /// A worker is running (pending or cancelled). Any thread.
  bool busy() const;

 private:
  struct Job {
    std::thread thread;
    std::atomic<bool> done{false};
    CalibrationOutcome outcome;
  };
  void collect_finished();

  std::shared_ptr<CalibrationService> service_;
  Notify notify_;
  std::unique_ptr<Job> job_;  // running, or finished and not yet collected
  bool pending_ = false;      // a program waits for job_
};

}  // namespace krcell::vision
