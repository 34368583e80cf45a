#include "vision/plugin/calib_function.h"

#include "vision/config_dat.h"
#include "vision/error.h"

namespace krcell::vision {
namespace {

constexpr auto kCallInvalid = static_cast<std::int32_t>(VisionErrc::kKrlCallInvalid);

vm::HostReply error(std::string text) {
  vm::HostReply r;
  r.status = vm::HostReply::Status::Error;
  r.error = kCallInvalid;
  r.text = std::move(text);
  return r;
}

vm::HostReply done(int status) {
  vm::HostReply r;
  r.status = vm::HostReply::Status::Done;
  r.value.kind = vm::HostValue::Kind::Int;
  r.value.i = status;
  return r;
}

}  // namespace

CalibBaseFunction::CalibBaseFunction(std::shared_ptr<CalibrationService> service, Notify notify)
    : service_(std::move(service)), notify_(std::move(notify)) {
  service_->set_persist(false);
}

CalibBaseFunction::~CalibBaseFunction() {
  if (job_ && job_->thread.joinable()) job_->thread.join();
}

bool CalibBaseFunction::busy() const {
  return job_ && !job_->done.load(std::memory_order_acquire);
}

void CalibBaseFunction::collect_finished() {
  if (job_ && job_->done.load(std::memory_order_acquire)) {
    job_->thread.join();  // finished: returns at once
    job_.reset();
  }
}

vm::HostReply CalibBaseFunction::call(const std::vector<vm::HostValue>& args) {
  if (args.size() != 1 || args[0].kind != vm::HostValue::Kind::Int) {
    static constexpr const char* kKind[] = {"INT", "REAL", "BOOL", "CHAR", "CHAR[]"};
    std::string got;
    for (const auto& a : args) {
      got += (got.empty() ? "" : ", ") + std::string(kKind[static_cast<int>(a.kind) % 5]);
    }
    return error("VISION_CALIB_BASE(n): one INT argument, the BASE_DATA index (got " +
                 (got.empty() ? std::string("none") : got) + ")");
  }
  if (pending_) return error("VISION_CALIB_BASE: called again while a call is pending");
  collect_finished();  // a cancelled call's result, dropped
  if (job_) {
    // The worker of a cancelled call still runs: busy, as a status for the program.
    CalibrationOutcome o;
    o.base = args[0].i;
    o.status = static_cast<int>(VisionErrc::kBusy);
    o.message = VisionError(VisionErrc::kBusy, service_->config().file,
                            "a base calibration is already running; try again when it is done")
                    .what();
    if (notify_) notify_(o);
    return done(o.status);
  }
  const int n = args[0].i;
  job_ = std::make_unique<Job>();
  Job* job = job_.get();
  std::shared_ptr<CalibrationService> svc = service_;
  job->thread = std::thread([job, svc, n] {
    // calibrate_base() never throws (every failure is a status); the worker only computes.
    job->outcome = svc->calibrate_base(n);
    job->done.store(true, std::memory_order_release);
  });
  pending_ = true;
  vm::HostReply r;
  r.status = vm::HostReply::Status::Pending;
  return r;
}

vm::HostReply CalibBaseFunction::poll() {
  if (!pending_ || !job_) return error("VISION_CALIB_BASE: poll without a pending call");
  if (!job_->done.load(std::memory_order_acquire)) {
    vm::HostReply r;
    r.status = vm::HostReply::Status::Pending;
    return r;
  }
  job_->thread.join();
  const CalibrationOutcome o = std::move(job_->outcome);
  job_.reset();
  pending_ = false;
  vm::HostReply r = done(o.status);
  if (o.status == 0 && o.result.accepted) {
    r.writes.emplace_back("BASE_DATA[" + std::to_string(o.base) + "]",
                          krl_frame_text(o.result.frame));
  }
  if (notify_) notify_(o);
  return r;
}

void CalibBaseFunction::cancel() noexcept {
  pending_ = false;  // the worker finishes on its own; collect_finished() drops the result
}

}  // namespace krcell::vision
