// A sequence on a render farm: its chunks, the Slurm scripts of `skelray submit`, and what Slurm answers.
#pragma once

#include <string>
#include <vector>

namespace tracer {

// One submission of a sequence to Slurm: a job array whose task K renders
// chunk K/N (`render ... --chunk K/N`), then an assembly job that runs once
// every task has succeeded (`render ... --assemble`). Paths are absolute,
// without a newline or a backslash (check_farm_path).
struct FarmJob {
  std::string binary = {};                    // skelray, as every node reaches it
  std::string workdir = {};                   // the render's relative paths start here (`--chdir`)
  std::vector<std::string> render_args = {};  // "render", FILE, options: as typed, without --chunk
  bool progress_json = true;                  // tasks add `--progress-format json` (unless render_args set one)
  std::string folder = {};                    // the scripts and the logs
  std::string name = "skelray";               // the array's job name; the assembly's is NAME-assemble
  int frames = 1;                             // frames the sequence renders (after --frames, --frame-step)
  int tasks = 1;                              // array tasks, one chunk each (1 to frames)
  std::string partition = {};                 // "" : the cluster's default
  std::string time = {};                      // each job's time limit, Slurm's syntax; "" : the partition's
  int cpus_per_task = 0;                      // 0: Slurm's default
};

// Array tasks for `frames` frames at most `frames_per_task` each: the
// ceiling of the quotient (at least 1). Task K renders `chunk_of` K/N
// (tracer/sequence/sequence.h), never more than `frames_per_task`.
int farm_task_count(int frames, int frames_per_task);

// `word` quoted for a POSIX shell: as it is where it holds only safe
// characters, else in single quotes ('\'' for a quote inside).
std::string shell_quote(const std::string& word);

// The sbatch script of the job array: #SBATCH lines (name, --array=1-N,
// --requeue, --chdir, one log per task, partition, time, CPUs), then
// `exec BINARY render ARGS --chunk $SLURM_ARRAY_TASK_ID/N`.
std::string farm_array_script(const FarmJob& job);

// The sbatch script of the assembly: it runs after `array_job_id`
// succeeded (afterok; Slurm cancels it if a task failed) and checks every
// frame with `render ARGS --assemble`.
std::string farm_assembly_script(const FarmJob& job, const std::string& array_job_id);

// The log of array task `task` ("3"), and the assembly's log.
std::string farm_task_log(const FarmJob& job, const std::string& task);
std::string farm_assembly_log(const FarmJob& job);

// "" if `text` is a time limit sbatch takes (minutes, MM:SS, HH:MM:SS,
// D-HH, D-HH:MM, D-HH:MM:SS, UNLIMITED), else what was expected.
std::string check_slurm_time(const std::string& text);

// "" if `text` may stand in an #SBATCH line (a partition or job name:
// letters, digits and ._-+,), else what was expected.
std::string check_slurm_word(const std::string& option, const std::string& text);

// "" if `path` can stand in an #SBATCH line and a log name (no newline,
// no backslash: sbatch would take it for "no patterns"), else what is wrong.
std::string check_farm_path(const std::string& what, const std::string& path);

// The job id in what `sbatch --parsable` printed ("1234" or
// "1234;cluster"); "" if it printed none.
std::string parse_sbatch_job_id(const std::string& output);

// One record of `scontrol show job -o`: a job, or an array's task or
// pending tasks ("3-4").
struct SlurmJobRecord {
  std::string job_id = {};   // JobId
  std::string task = {};     // ArrayTaskId, "" for a plain job
  std::string state = {};    // JobState: PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, ...
  std::string reason = {};   // Reason
  std::string exit_code = {};  // ExitCode "status:signal"
};

// The records of `scontrol show job -o` output, one a line (lines that are
// not records are skipped).
std::vector<SlurmJobRecord> parse_scontrol_jobs(const std::string& text);

// Whether a job in `state` has ended for good: COMPLETED, FAILED,
// CANCELLED, TIMEOUT, NODE_FAIL, PREEMPTED, BOOT_FAIL, DEADLINE,
// OUT_OF_MEMORY (a requeued job is not).
bool slurm_state_final(const std::string& state);

}  // namespace tracer
