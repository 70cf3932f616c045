// `skelray render`: the options made a job, its inputs loaded, and the job run with Ctrl-C watched.
#include <csignal>
#include <cstdio>

#include "tracer/cli/commands.h"
#include "tracer/job/render_job.h"

namespace tracer {
namespace {

// What SIGINT, SIGTERM and SIGHUP ask of the render in progress: stop at
// the next tile; the unfinished frame is dropped and the exit code is 128 +
// the signal. A closed terminal (SIGHUP) stops it the same way.
StopRequest stop_request;

void on_signal(int sig) {
  stop_request.signal = sig;
  stop_request.requested = true;
}

}  // namespace

int run_render(const RenderOptions& options) {
  RenderJob job;
  if (std::string err = make_render_job(options, job); !err.empty()) {
    std::fprintf(stderr, "skelray render: error: %s\n", err.c_str());
    return kExitBadInput;
  }
  LoadReport report;
  const std::optional<RenderInputs> inputs = load_render_inputs(job, report);
  print_report(report);
  if (!inputs) return kExitBadInput;
  stop_request.requested = false;
  stop_request.signal = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  return run_render_job(job, *inputs, stop_request);
}

}  // namespace tracer
