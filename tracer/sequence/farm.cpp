// The scripts `skelray submit` hands to Slurm, and what it reads back from sbatch and scontrol.
#include "tracer/sequence/farm.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <sstream>
#include <string_view>

namespace tracer {
namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// Splits `s` at every `sep`.
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  size_t from = 0;
  for (size_t at; (at = s.find(sep, from)) != std::string::npos; from = at + 1) parts.push_back(s.substr(from, at - from));
  parts.push_back(s.substr(from));
  return parts;
}

bool has_word(const std::vector<std::string>& words, const std::string& option) {
  return std::any_of(words.begin(), words.end(),
                     [&](const std::string& w) { return w == option || w.rfind(option + "=", 0) == 0; });
}

// The #SBATCH lines both jobs share: where they run and with what.
std::string common_lines(const FarmJob& job) {
  std::string s = "#SBATCH --chdir=" + shell_quote(job.workdir) + "\n";
  if (!job.partition.empty()) s += "#SBATCH --partition=" + job.partition + "\n";
  if (!job.time.empty()) s += "#SBATCH --time=" + job.time + "\n";
  if (job.cpus_per_task > 0) s += "#SBATCH --cpus-per-task=" + std::to_string(job.cpus_per_task) + "\n";
  return s;
}

// `path` as sbatch's --output takes it: a % doubled, so none is a pattern.
std::string output_path(const std::string& path) {
  std::string out;
  for (char c : path) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

// `exec BINARY render ARGS`, each word quoted.
std::string render_command(const FarmJob& job) {
  std::string s = "exec " + shell_quote(job.binary);
  for (const std::string& a : job.render_args) s += " " + shell_quote(a);
  return s;
}

}  // namespace

int farm_task_count(int frames, int frames_per_task) {
  if (frames <= 0 || frames_per_task <= 0) return 1;
  return int((int64_t(frames) + frames_per_task - 1) / frames_per_task);
}

std::string shell_quote(const std::string& word) {
  // '#' starts a comment only at the start of a word.
  const bool safe = !word.empty() && word[0] != '#' && std::all_of(word.begin(), word.end(), [](unsigned char c) {
    return std::isalnum(c) || std::string_view("_-./,:=+@%#").find(char(c)) != std::string_view::npos;
  });
  if (safe) return word;
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string farm_task_log(const FarmJob& job, const std::string& task) { return job.folder + "/task-" + task + ".log"; }

std::string farm_assembly_log(const FarmJob& job) { return job.folder + "/assemble.log"; }

std::string farm_array_script(const FarmJob& job) {
  const std::string n = std::to_string(job.tasks);
  std::string s = "#!/bin/sh\n";
  s += "# skelray submit: " + std::to_string(job.frames) + " frames in " + n +
       " tasks, task K rendering chunk K/" + n + " (written by skelray submit; sbatch runs it).\n";
  s += "#SBATCH --job-name=" + job.name + "\n";
  s += "#SBATCH --array=1-" + n + "\n";
  // A task on a node that fails is run again; the frames it wrote stay.
  s += "#SBATCH --requeue\n";
  s += "#SBATCH --output=" + shell_quote(output_path(job.folder) + "/task-%a.log") + "\n";
  s += "#SBATCH --open-mode=append\n";
  s += common_lines(job);
  s += "echo \"skelray submit: task $SLURM_ARRAY_TASK_ID/" + n + " of job $SLURM_ARRAY_JOB_ID on $(hostname)\" >&2\n";
  s += render_command(job) + " --chunk \"$SLURM_ARRAY_TASK_ID/" + n + "\"";
  if (job.progress_json && !has_word(job.render_args, "--progress-format")) s += " --progress-format json";
  return s + "\n";
}

std::string farm_assembly_script(const FarmJob& job, const std::string& array_job_id) {
  std::string s = "#!/bin/sh\n";
  s += "# skelray submit: checks every frame of job " + array_job_id +
       " is whole, then writes the contact sheet and movie if asked.\n";
  s += "#SBATCH --job-name=" + job.name + "-assemble\n";
  s += "#SBATCH --dependency=afterok:" + array_job_id + "\n";
  // Once a task has failed, afterok can never hold: Slurm cancels this job
  // rather than keep it pending for ever.
  s += "#SBATCH --kill-on-invalid-dep=yes\n";
  s += "#SBATCH --output=" + shell_quote(output_path(farm_assembly_log(job))) + "\n";
  s += common_lines(job);
  s += render_command(job) + " --assemble\n";
  return s;
}

std::string check_slurm_time(const std::string& text) {
  const std::string expected =
      "expected a time limit as Slurm writes it (minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS or UNLIMITED), "
      "found '" + text + "'";
  if (text == "UNLIMITED" || text == "INFINITE") return {};
  // Days, then one to three numbers: with days H, H:M or H:M:S; without, M, M:S or H:M:S.
  std::string rest = text;
  if (const size_t dash = text.find('-'); dash != std::string::npos) {
    if (!all_digits(text.substr(0, dash))) return expected;
    rest = text.substr(dash + 1);
  }
  const std::vector<std::string> parts = split(rest, ':');
  if (parts.size() > 3 || !std::all_of(parts.begin(), parts.end(), all_digits)) return expected;
  if (std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.size() > 9; })) return expected;
  return {};
}

std::string check_slurm_word(const std::string& option, const std::string& text) {
  const bool ok = !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) {
    return std::isalnum(c) || std::string_view("._-+,").find(char(c)) != std::string_view::npos;
  });
  if (ok) return {};
  return option + " expects letters, digits and . _ - + , only, found '" + text + "'";
}

std::string check_farm_path(const std::string& what, const std::string& path) {
  if (path.find_first_of("\n\r\\") == std::string::npos) return {};
  return what + " '" + path + "' holds a newline or a backslash, which sbatch scripts and log names cannot";
}

std::string parse_sbatch_job_id(const std::string& output) {
  std::istringstream lines(output);
  std::string line, last;
  while (std::getline(lines, line))
    if (!line.empty()) last = line;
  const std::string id = last.substr(0, last.find(';'));
  return all_digits(id) ? id : std::string();
}

std::vector<SlurmJobRecord> parse_scontrol_jobs(const std::string& text) {
  std::vector<SlurmJobRecord> records;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    SlurmJobRecord r;
    bool id = false, state = false, task = false, reason = false, exit_code = false;
    std::istringstream words(line);
    // The first of each key counts: a later word of a path with spaces
    // cannot pass for one.
    for (std::string w; words >> w;) {
      auto take = [&](const char* key, std::string& out, bool& seen) {
        const std::string k = std::string(key) + "=";
        if (seen || w.rfind(k, 0) != 0) return;
        out = w.substr(k.size());
        seen = true;
      };
      take("JobId", r.job_id, id);
      take("ArrayTaskId", r.task, task);
      take("JobState", r.state, state);
      take("Reason", r.reason, reason);
      take("ExitCode", r.exit_code, exit_code);
    }
    if (id && state) records.push_back(r);
  }
  return records;
}

bool slurm_state_final(const std::string& state) {
  for (const char* s : {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL", "DEADLINE",
                        "OUT_OF_MEMORY"})
    if (state == s) return true;
  return false;
}

}  // namespace tracer
