#include "farm/slurm.h"

#include "util/hash.h"

#include "util/error.h"
#include "util/format.h"
#include "util/printable.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <iomanip>
#include <set>
#include <sstream>

namespace hamilton::farm {

namespace {

/// `values` as comma-separated items: an ascending run of constant step becomes
/// "A-B" (step 1, 2 or more values) or "A-BxS" (3 or more, only when allowSteps),
/// everything else single values.
std::string formatRuns(const std::vector<int>& values, bool allowSteps)
{
    std::string out;
    auto append = [&out](const std::string& item) {
        if (!out.empty()) out += ',';
        out += item;
    };
    std::size_t i = 0;
    while (i < values.size()) {
        std::size_t j = i + 1;
        long long step = j < values.size() ? (long long)values[j] - values[i] : 0;
        if (step > 0 && (step == 1 || allowSteps)) {
            while (j + 1 < values.size() && (long long)values[j + 1] - values[j] == step) ++j;
        }
        const std::size_t count = j < values.size() ? j - i + 1 : 1;
        // Two frames with a step other than 1 read better as "1,3" than "1-3x2".
        if (count >= 3 || (count == 2 && step == 1)) {
            std::string item = std::to_string(values[i]) + "-" + std::to_string(values[j]);
            if (step != 1) item += "x" + std::to_string(step);
            append(item);
            i = j + 1;
        } else {
            append(std::to_string(values[i]));
            i += 1;
        }
    }
    return out;
}


std::string stemOf(const std::string& path)
{
    std::string name = path.substr(path.find_last_of('/') + 1);
    const std::size_t dot = name.find_last_of('.');
    if (dot != std::string::npos && dot > 0) name.erase(dot);
    std::string safe;
    for (char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                        c == '-' || c == '_' || c == '.';
        safe += ok ? c : '_';
    }
    return safe.empty() ? "scene" : safe;
}

std::vector<std::string> splitWords(const std::string& line)
{
    std::istringstream in(line);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    return words;
}

bool parsePositive(const std::string& text, int* value)
{
    if (text.empty() || text.size() > 9) return false;
    int v = 0;
    for (char c : text) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + (c - '0');
    }
    *value = v;
    return true;
}

std::string outputArguments(const SlurmRequest& r)
{
    std::string args = " --output " + shellQuote(r.output);
    if (!r.vdb.empty()) args += " --vdb " + shellQuote(r.vdb);
    for (const std::string& o : r.overrides) args += " --set " + shellQuote(o);
    return args;
}

std::string commonDirectives(const SlurmRequest& r)
{
    std::string s;
    if (!r.partition.empty()) s += "#SBATCH --partition=" + directiveQuote(r.partition) + "\n";
    return s;
}

/// Throws ValueError when a text that reaches a script holds a control character:
/// a newline ends a `#SBATCH` comment and starts a command, and no quoting keeps
/// every reader (sbatch's directive parser, bash, a log) safe from the others.
void checkScriptText(const char* what, const std::string& text)
{
    for (std::size_t i = 0; i < text.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (c >= 0x20 && c != 0x7f) continue;
        char code[8];
        std::snprintf(code, sizeof code, "0x%02x", unsigned(c));
        throw ValueError(std::string(what) + " " + quotedName(text) + " holds the control character " + code +
                         " at byte " + std::to_string(i) +
                         "; a farm script takes no control characters (expected printable text)");
    }
}


} // namespace

std::string formatFrameList(const std::vector<int>& frames) { return formatRuns(frames, true); }

std::vector<std::vector<int>> chunkFrames(const std::vector<int>& frames, int chunkSize)
{
    if (chunkSize < 1) throw ValueError("--chunk must be at least 1 (got " + std::to_string(chunkSize) + ")");
    if (frames.empty()) throw ValueError("no frames to render");
    std::vector<std::vector<int>> chunks;
    for (std::size_t i = 0; i < frames.size(); i += std::size_t(chunkSize)) {
        const std::size_t end = std::min(frames.size(), i + std::size_t(chunkSize));
        chunks.emplace_back(frames.begin() + std::ptrdiff_t(i), frames.begin() + std::ptrdiff_t(end));
    }
    return chunks;
}

std::string arraySpec(const std::vector<int>& indices, int maxRunning)
{
    if (indices.empty()) throw ValueError("no array tasks to submit");
    std::string spec = formatRuns(indices, false);
    if (maxRunning > 0) spec += "%" + std::to_string(maxRunning);
    return spec;
}

std::string shellQuote(const std::string& word)
{
    bool plain = !word.empty();
    for (char c : word) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                        c == '/' || c == '.' || c == '_' || c == '-' || c == '+' || c == ',' ||
                        c == ':' || c == '=' || c == '@' || c == '%';
        if (!ok) plain = false;
    }
    if (plain) return word;
    std::string out = "'";
    for (char c : word) {
        if (c == '\'') out += "'\\''";
        else out += c;
    }
    return out + "'";
}

void checkScriptTexts(const SlurmRequest& r)
{
    checkScriptText("the hamilton path", r.hamilton);
    checkScriptText("the scene", r.scene);
    checkScriptText("--output", r.output);
    checkScriptText("--vdb", r.vdb);
    for (const std::string& o : r.overrides) checkScriptText("--set", o);
    checkScriptText("the frame list", r.frames);
    checkScriptText("the job name", r.jobName);
    checkScriptText("--partition", r.partition);
    checkScriptText("the log directory", r.logDir);
    checkScriptText("--summary", r.summary);
}

std::string directiveQuote(const std::string& value)
{
    bool plain = !value.empty();
    for (char c : value) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                        c == '/' || c == '.' || c == '_' || c == '-' || c == '+' || c == ',' || c == ':' ||
                        c == '=' || c == '@' || c == '%';
        if (!ok) plain = false;
    }
    if (plain) return value;
    std::string out = "\"";
    for (char c : value) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

std::string jobNameFor(const SlurmRequest& r, int chunkSize)
{
    std::uint64_t h = fnv1a(r.scene);
    for (const std::string& part : {r.frames, std::to_string(chunkSize), r.output, r.vdb}) {
        h = fnv1a("\x1f" + part, h);
    }
    for (const std::string& o : r.overrides) h = fnv1a("\x1e" + o, h);
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08x", unsigned(h ^ (h >> 32)));
    return "hamilton-" + stemOf(r.scene) + "-" + hex;
}

std::string arrayScript(const SlurmRequest& r)
{
    checkScriptTexts(r);
    std::ostringstream s;
    s << "#!/bin/bash\n"
         "# Written by `hamilton farm slurm`: array task i renders chunk i of the frames\n"
         "# with --resume. Run the same command again to submit only the chunks that\n"
         "# still have missing or incomplete frames.\n"
      << "#SBATCH --job-name=" << r.jobName << "\n"
      << "#SBATCH --array=" << arraySpec(r.submit, r.maxRunning) << "\n"
      << "#SBATCH --ntasks=1\n"
      << "#SBATCH --cpus-per-task=" << r.cpusPerTask << "\n"
      << "#SBATCH --output=" << directiveQuote(r.logDir + "/%A_%a.log") << "\n"
      << commonDirectives(r) << "set -euo pipefail\n"
      << "chunks=(\n";
    for (std::size_t i = 0; i < r.chunks.size(); ++i) {
        s << "  [" << i << "]=" << formatFrameList(r.chunks[i]) << "\n";
    }
    s << ")\n"
      << "frames=${chunks[$SLURM_ARRAY_TASK_ID]}\n"
      << "echo \"hamilton farm: task $SLURM_ARRAY_TASK_ID of job $SLURM_ARRAY_JOB_ID renders frames $frames on "
         "$(hostname)\" >&2\n"
      << "exec " << shellQuote(r.hamilton) << " render " << shellQuote(r.scene) << " --frames \"$frames\""
      << outputArguments(r) << " --resume --threads \"${SLURM_CPUS_PER_TASK:-1}\"\n";
    return s.str();
}

std::string summaryScript(const SlurmRequest& r)
{
    checkScriptTexts(r);
    std::ostringstream s;
    s << "#!/bin/bash\n"
         "# Written by `hamilton farm slurm`: runs after the array and checks that every\n"
         "# frame is complete; writes the summary and fails when frames are missing.\n"
      << "#SBATCH --job-name=" << r.jobName << "-summary\n"
      << "#SBATCH --ntasks=1\n"
      << "#SBATCH --cpus-per-task=1\n"
      << "#SBATCH --output=" << directiveQuote(r.logDir + "/%j.summary.log") << "\n"
      << commonDirectives(r) << "set -euo pipefail\n"
      << "exec " << shellQuote(r.hamilton) << " farm status " << shellQuote(r.scene) << " --frames "
      << shellQuote(r.frames) << outputArguments(r)
      << " --chunk " << (r.chunks.empty() ? 1 : r.chunks.front().size()) << " --summary " << shellQuote(r.summary)
      << "\n";
    return s.str();
}

std::string summaryDependency(const std::string& arrayJobId, const std::vector<std::string>& earlier)
{
    std::string dep = "afterok:" + arrayJobId;
    for (const std::string& id : earlier) dep += ",afterany:" + id;
    return dep;
}

std::vector<std::string> summarySbatchArguments(const std::string& dependency,
                                                const std::string& summaryScriptPath)
{
    return {"--parsable", "--dependency=" + dependency, "--kill-on-invalid-dep=yes", summaryScriptPath};
}

ClusterInfo parseSinfo(const std::string& text)
{
    ClusterInfo info;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        const std::vector<std::string> w = splitWords(line);
        if (w.empty()) continue;
        int cpus = 0;
        if (w.size() != 2 || !parsePositive(w[1], &cpus)) {
            throw ValueError("unexpected line from sinfo: '" + line + "' (expected: PARTITION CPUS)");
        }
        std::string partition = w[0];
        if (partition.back() == '*') {
            partition.pop_back();
            info.defaultPartition = partition;
        }
        int& best = info.maxCpusPerNode[partition];
        if (cpus > best) best = cpus;
    }
    return info;
}

void checkCounts(int chunkSize, int cpusPerTask)
{
    if (chunkSize < 1) throw ValueError("--chunk must be at least 1 (got " + std::to_string(chunkSize) + ")");
    if (cpusPerTask < 1) {
        throw ValueError("--cpus-per-task must be at least 1 (got " + std::to_string(cpusPerTask) + ")");
    }
}

void checkRequest(int chunkSize, int cpusPerTask, const std::string& partition, const ClusterInfo& cluster)
{
    checkCounts(chunkSize, cpusPerTask);
    std::string names;
    for (const auto& [name, cpus] : cluster.maxCpusPerNode) names += (names.empty() ? "" : ", ") + name;
    if (names.empty()) throw ValueError("the Slurm cluster has no partitions with nodes");
    std::string p = partition;
    if (p.empty()) {
        if (cluster.defaultPartition.empty()) {
            throw ValueError("the Slurm cluster has no default partition: choose one with --partition (" +
                             names + ")");
        }
        p = cluster.defaultPartition;
    }
    const auto it = cluster.maxCpusPerNode.find(p);
    if (it == cluster.maxCpusPerNode.end()) {
        throw ValueError("unknown Slurm partition '" + p + "' (partitions: " + names + ")");
    }
    if (cpusPerTask > it->second) {
        throw ValueError("--cpus-per-task " + std::to_string(cpusPerTask) + " exceeds every node of partition '" +
                         p + "' (at most " + std::to_string(it->second) +
                         " CPUs): Slurm would leave the job pending forever");
    }
}

std::string parseSbatchJobId(const std::string& text)
{
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> w = splitWords(line);
        std::string candidate;
        if (w.size() == 4 && w[0] == "Submitted" && w[1] == "batch" && w[2] == "job") candidate = w[3];
        else if (w.size() == 1) candidate = w[0].substr(0, w[0].find(';'));
        int id = 0;
        if (parsePositive(candidate, &id)) return candidate;
    }
    throw ValueError("no job id in sbatch's answer: '" + text + "'");
}

std::vector<QueuedTask> parseSqueueTasks(const std::string& text)
{
    std::vector<QueuedTask> tasks;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        const std::vector<std::string> w = splitWords(line);
        int jobId = 0, index = 0;
        if (w.size() != 2 || !parsePositive(w[0], &jobId) || !parsePositive(w[1], &index)) continue;
        tasks.push_back({w[0], index});
    }
    return tasks;
}

const char* frameStateName(FrameState state)
{
    switch (state) {
    case FrameState::Done: return "done";
    case FrameState::Missing: return "missing";
    case FrameState::Incomplete: return "incomplete";
    }
    return "?";
}

std::ostream& operator<<(std::ostream& os, const SequenceStatus& s)
{
    auto line = [&os](const char* name, const std::vector<int>& frames) {
        os << name << ": " << frames.size();
        if (!frames.empty()) os << " (" << formatFrameList(frames) << ")";
        os << "\n";
    };
    std::vector<int> all = s.done;
    all.insert(all.end(), s.missing.begin(), s.missing.end());
    all.insert(all.end(), s.incomplete.begin(), s.incomplete.end());
    std::set<int> sorted(all.begin(), all.end());
    line("frames", std::vector<int>(sorted.begin(), sorted.end()));
    line("done", s.done);
    line("missing", s.missing);
    line("incomplete", s.incomplete);
    return os;
}

std::string timingLine(const std::string& key, const std::vector<double>& seconds, const std::string& source)
{
    if (seconds.empty()) return key + ": unknown (" + source + ": no samples)\n";
    std::vector<double> s = seconds;
    std::sort(s.begin(), s.end());
    double sum = 0;
    for (double v : s) sum += v;
    const std::size_t mid = s.size() / 2;
    const double median = s.size() % 2 ? s[mid] : 0.5 * (s[mid - 1] + s[mid]);
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << key << ": median " << median << " s, mean "
       << sum / double(s.size()) << " s, min " << s.front() << " s, max " << s.back() << " s over "
       << countOf((long long)s.size(), "frame") << " (" << source << ")\n";
    return os.str();
}

std::vector<int> chunksToRender(const std::vector<std::vector<int>>& chunks, const SequenceStatus& status)
{
    const std::set<int> done(status.done.begin(), status.done.end());
    std::vector<int> indices;
    for (std::size_t i = 0; i < chunks.size(); ++i) {
        for (int f : chunks[i]) {
            if (!done.count(f)) {
                indices.push_back(int(i));
                break;
            }
        }
    }
    return indices;
}

} // namespace hamilton::farm
