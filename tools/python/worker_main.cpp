// alvinn-py-worker: the process behind the Python module's calls (tools/python/wire.h). The
// module links none of the project's libraries; everything runs here, on the same code as
// the command line: an environment (one SUMO simulation per process, so one worker per
// alvinn.Env), reading and writing episode files, loading models and running their forward,
// and `alvinn train` itself. Requests come one at a time; each gets one reply. Bad input is
// an {"error": MESSAGE} reply with the command line's message; the worker then goes on.
// It ends at the end of its request pipe, at a "close" request, or with its parent.

#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "nets/acting.h"
#include "nets/bins.h"
#include "nets/isa.h"
#include "nets/model_file.h"
#include "nets/network.h"
#include "tools/commands.h"
#include "tools/python/env_session.h"
#include "tools/python/wire.h"

namespace alvinn::python {
namespace {

using nlohmann::json;

// Appends `n` elements of `data` as array `name` to a reply.
template <typename T>
void add_array(Reply& r, const std::string& name, const char* dtype,
               std::vector<std::int64_t> shape, const T* data, std::size_t n) {
  json& arrays = r.header["arrays"];
  if (arrays.is_null()) arrays = json::array();
  arrays.push_back(
      {{"name", name}, {"dtype", dtype}, {"shape", shape}, {"offset", r.payload.size()}});
  r.payload.append(reinterpret_cast<const char*>(data), n * sizeof(T));
}

template <typename T>
void add_vector(Reply& r, const std::string& name, const char* dtype, const std::vector<T>& v) {
  add_array(r, name, dtype, {static_cast<std::int64_t>(v.size())}, v.data(), v.size());
}

Reply read_episode(const json& req) {
  const std::string path = req.at("path").get<std::string>();
  const datasets::Episode e = datasets::read_episode_file_checked(path);
  Reply r;
  const auto n = static_cast<std::int64_t>(e.steps());
  add_array(r, "frames", "uint8", {n, e.rows, e.cols, e.channels}, e.frames.data(),
            e.frames.size());
  add_vector(r, "time_s", "float64", e.time_s);
  add_vector(r, "expert_curvature_per_m", "float64", e.expert_curvature_per_m);
  add_vector(r, "expert_bin", "int32", e.expert_bin);
  add_vector(r, "driver_curvature_per_m", "float64", e.driver_curvature_per_m);
  add_vector(r, "driver_is_expert", "uint8", e.driver_is_expert);
  if (!e.driver_output.empty()) {
    add_array(r, "driver_output", "float32",
              {n, static_cast<std::int64_t>(e.driver_output.size()) / std::max<std::int64_t>(n, 1)},
              e.driver_output.data(), e.driver_output.size());
  }
  add_vector(r, "pose_x_m", "float64", e.x_m);
  add_vector(r, "pose_y_m", "float64", e.y_m);
  add_vector(r, "pose_heading_rad", "float64", e.heading_rad);
  add_vector(r, "pose_speed_mps", "float64", e.speed_mps);
  add_vector(r, "lateral_offset_m", "float64", e.lateral_offset_m);
  add_vector(r, "heading_error_rad", "float64", e.heading_error_rad);
  add_vector(r, "intervention", "uint8", e.intervention);
  // Files written before commands existed: follow-lane (0) at every step.
  const std::vector<std::uint8_t> commands =
      e.commands.empty() ? std::vector<std::uint8_t>(e.steps(), 0) : e.commands;
  add_vector(r, "commands", "uint8", commands);
  r.header["attrs"] = {{"scenario", e.scenario},
                       {"seed", e.seed},
                       {"dagger_iteration", e.dagger_iteration},
                       {"beta", e.beta},
                       {"camera_json", e.camera_json},
                       {"bins_n", e.bins.count},
                       {"bins_kappa_max_per_m", e.bins.kappa_max_per_m},
                       {"bins_sigma_bins", e.bins.sigma_bins},
                       {"control_rate_hz", e.control_rate_hz},
                       {"program_version", e.program_version}};
  return r;
}

// A typed view of array `name` of a request's payload, checked against `count` elements.
template <typename T>
std::vector<T> request_array(const json& req, const std::string& payload, const std::string& name,
                             std::size_t count) {
  const json& a = req.at("arrays").at(name);
  const std::size_t offset = a.at("offset").get<std::size_t>();
  if (offset + count * sizeof(T) > payload.size())
    throw Error("alvinn", "internal: array '" + name + "' runs past the request's payload");
  // Copied out: an array's offset in the payload need not be aligned for T.
  std::vector<T> out(count);
  if (count > 0) std::memcpy(out.data(), payload.data() + offset, count * sizeof(T));
  return out;
}

Reply write_episode(const json& req, const std::string& payload) {
  datasets::Episode e;
  const std::size_t n = req.at("steps").get<std::size_t>();
  e.rows = req.at("rows").get<int>();
  e.cols = req.at("cols").get<int>();
  e.channels = req.at("channels").get<int>();
  e.scenario = req.value("scenario", "python");
  e.seed = req.value("seed", std::uint64_t{0});
  e.dagger_iteration = req.value("dagger_iteration", 0);
  e.beta = req.value("beta", 1.0);
  e.control_rate_hz = req.value("control_rate_hz", 10.0);
  e.program_version = ALVINN_VERSION;
  const std::vector<std::uint8_t> frames =
      request_array<std::uint8_t>(req, payload, "frames", n * e.frame_bytes());
  const std::vector<double> expert =
      request_array<double>(req, payload, "expert_curvature_per_m", n);
  const std::vector<double> driver =
      request_array<double>(req, payload, "driver_curvature_per_m", n);
  const std::vector<std::uint8_t> who =
      request_array<std::uint8_t>(req, payload, "driver_is_expert", n);
  const std::vector<double> offset = request_array<double>(req, payload, "lateral_offset_m", n);
  const std::vector<std::uint8_t> intervention =
      request_array<std::uint8_t>(req, payload, "intervention", n);
  const double dt = 1.0 / e.control_rate_hz;
  for (std::size_t i = 0; i < n; ++i) {
    datasets::Step s;
    s.time_s = static_cast<double>(i) * dt;
    s.expert_curvature_per_m = expert[i];
    s.expert_bin = e.bins.nearest_bin(static_cast<float>(expert[i]));  // as the recorder does
    s.driver_curvature_per_m = driver[i];
    s.driver_is_expert = who[i] != 0;
    s.lateral_offset_m = offset[i];
    s.intervention = intervention[i] != 0;
    e.append(s,
             std::span<const std::uint8_t>(frames.data() + i * e.frame_bytes(), e.frame_bytes()));
  }
  const auto problems = e.problems();
  if (!problems.empty()) {
    std::string text;
    for (const auto& p : problems) text += (text.empty() ? "" : "; ") + p;
    throw Error(req.at("dir").get<std::string>(), "cannot write this episode: " + text);
  }
  datasets::DatasetWriter writer(req.at("dir").get<std::string>());
  const datasets::ManifestEntry entry = writer.add(e);
  Reply r;
  r.header["file"] = (writer.dir() / entry.file).string();
  r.header["episodes"] = writer.manifest().episodes.size();
  return r;
}

// Models loaded by this worker, by the id the module gave them.
std::map<int, nets::Model>& models() {
  static std::map<int, nets::Model> m;
  return m;
}

Reply load_model(const json& req) {
  const std::string path = req.at("path").get<std::string>();
  nets::Model model = nets::load_model(path);
  static int next_id = 0;
  const int id = next_id++;
  Reply r;
  r.header["id"] = id;
  r.header["architecture"] = model.architecture;
  r.header["head"] = nets::head_name(model.head);
  r.header["bins"] = {{"count", model.bins.count},
                      {"kappa_max_per_m", model.bins.kappa_max_per_m},
                      {"sigma_bins", model.bins.sigma_bins}};
  r.header["input_shape"] = {model.input.height, model.input.width, model.input.channels};
  r.header["outputs"] = model.net.output_shape().size();
  r.header["command_categories"] = model.net.condition_categories();
  models().emplace(id, std::move(model));
  return r;
}

// The model's forward on a batch of frames (N x rows x cols x channels, HWC as the camera
// gives them) in chunks, exactly as a NetPolicy drives: output units, their softmax (bins
// head; the recorded driver_output) and the decoded curvature.
Reply predict(const json& req, const std::string& payload) {
  const auto it = models().find(req.at("id").get<int>());
  if (it == models().end()) throw Error("alvinn.Model", "predict() on a closed model");
  nets::Model& m = it->second;
  const nets::InputSpec& in = m.input;
  const std::size_t n = req.at("n").get<std::size_t>();
  const std::size_t frame = static_cast<std::size_t>(in.height) * in.width * in.channels;
  const std::vector<std::uint8_t> frames =
      request_array<std::uint8_t>(req, payload, "frames", n * frame);
  // The route commands of a command-conditioned model (one uint8 per frame, checked by
  // alvinn.Model.predict); none for a model without a command input.
  const int categories = m.net.condition_categories();
  const std::vector<std::uint8_t> commands =
      categories > 0 ? request_array<std::uint8_t>(req, payload, "commands", n)
                     : std::vector<std::uint8_t>();
  const std::size_t units = m.net.output_shape().size();
  std::vector<float> outputs(n * units), probs(n * units);
  std::vector<double> curvature(n);
  // A batch of one is prepared as a NetPolicy prepares it, so that a closed loop driven from
  // Python steers bit for bit like `alvinn drive`.
  const int kChunk = static_cast<int>(std::min<std::size_t>(256, std::max<std::size_t>(n, 1)));
  nets::Workspace ws;
  ws.prepare(m.net, kChunk);
  std::vector<std::uint8_t> chw(frame * kChunk);
  for (std::size_t at = 0; at < n; at += kChunk) {
    const int b = static_cast<int>(std::min<std::size_t>(kChunk, n - at));
    const std::uint8_t* src = frames.data() + at * frame;
    if (in.channels > 1) {
      const int hw = in.height * in.width;
      for (int k = 0; k < b; ++k)
        for (int p = 0; p < hw; ++p)
          for (int c = 0; c < in.channels; ++c)
            chw[k * frame + c * hw + p] = src[k * frame + p * in.channels + c];
      src = chw.data();
    }
    nets::normalise_frames(in, src, b, ws.input());
    for (int k = 0; k < b && categories > 0; ++k) ws.condition()[k] = commands[at + k];
    m.net.forward(ws);
    for (int k = 0; k < b; ++k) {
      const std::span<const float> out(ws.output().data() + k * units, units);
      std::copy(out.begin(), out.end(), outputs.begin() + (at + k) * units);
      curvature[at + k] = nets::decode_curvature(m.head, m.bins, out);
      const std::span<float> p(probs.data() + (at + k) * units, units);
      if (m.head == nets::HeadKind::kBins)
        nets::softmax(out, p);
      else
        std::copy(out.begin(), out.end(), p.begin());
    }
  }
  Reply r;
  const auto sn = static_cast<std::int64_t>(n), su = static_cast<std::int64_t>(units);
  add_array(r, "outputs", "float32", {sn, su}, outputs.data(), outputs.size());
  add_array(r, "probabilities", "float32", {sn, su}, probs.data(), probs.size());
  add_array(r, "curvature_per_m", "float64", {sn}, curvature.data(), curvature.size());
  return r;
}

// `alvinn train ARGS...` in this process: the command line's own parser, checks, trainer
// and messages.
Reply train(const json& req) {
  CLI::App app{"alvinn"};
  app.require_subcommand(1);
  tools::register_train(app);
  std::vector<std::string> args = req.at("args").get<std::vector<std::string>>();
  args.insert(args.begin(), "train");
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    throw Error("alvinn train", e.what());
  }
  std::fflush(stdout);
  return Reply{};
}

Reply handle(const std::string& cmd, const json& req, const std::string& payload,
             std::unique_ptr<EnvSession>& env) {
  if (cmd == "version") {
    Reply r;
    r.header["version"] = ALVINN_VERSION;
    r.header["kernels"] = nets::kernels_summary();
    return r;
  }
  if (cmd == "read_episode") return read_episode(req);
  if (cmd == "write_episode") return write_episode(req, payload);
  if (cmd == "load_model") return load_model(req);
  if (cmd == "predict") return predict(req, payload);
  if (cmd == "free_model") {
    models().erase(req.at("id").get<int>());
    return Reply{};
  }
  if (cmd == "train") return train(req);
  if (cmd == "env_open") {
    env.reset();
    env = std::make_unique<EnvSession>(req.at("config"));
    return env->describe();
  }
  if (!env) throw Error("alvinn.Env", "'" + cmd + "' before the environment was made");
  if (cmd == "reset") return env->reset(req.at("seed").get<std::uint64_t>());
  if (cmd == "render") return env->render();
  throw Error("alvinn worker", "unknown request '" + cmd + "'");
}

// Set when the process cannot work at all (a bad ALVINN_ISA): every request gets it.
std::string& startup_error() {
  static std::string e;
  return e;
}

// The curvature of a binary "step" request (wire.h).
double step_curvature(const std::string& payload) {
  if (payload.size() != sizeof(double))
    throw Error("alvinn worker", "internal: a step request of " + std::to_string(payload.size()) +
                                     " bytes, not " + std::to_string(sizeof(double)));
  double k;
  std::memcpy(&k, payload.data(), sizeof k);
  return k;
}

int serve() {
  std::unique_ptr<EnvSession> env;
  MessageReader requests(kRequestFd);
  std::string header, payload;
  while (requests.receive(header, payload)) {
    Reply reply;
    bool quit = false;
    try {
      if (!startup_error().empty()) throw Error(startup_error());
      if (header == kStepHeader) {
        // The hot path: binary in and out, no JSON (wire.h).
        if (!env) throw Error("alvinn.Env", "'step' before the environment was made");
        reply = env->step(step_curvature(payload));
      } else {
        const json req = json::parse(header);
        const std::string cmd = req.at("cmd").get<std::string>();
        if (cmd == "close") {
          quit = true;
        } else {
          reply = handle(cmd, req, payload, env);
        }
        reply.header["ok"] = true;
      }
    } catch (const Error& e) {
      reply = Reply{};
      reply.header["error"] = e.what();
    } catch (const std::filesystem::filesystem_error& e) {
      reply = Reply{};
      reply.header["error"] = std::string(e.path1().empty() ? "file system" : e.path1().c_str()) +
                              ": " + e.code().message();
    } catch (const std::exception& e) {
      reply = Reply{};
      reply.header["error"] = std::string("unexpected error: ") + e.what();
    }
    const bool sent = reply.binary_header.empty()
                          ? send_message(kReplyFd, reply.header.dump(), reply.payload)
                          : send_message(kReplyFd, reply.binary_header, reply.payload);
    if (!sent || quit) break;
  }
  return 0;
}

}  // namespace
}  // namespace alvinn::python

int main(int argc, char** argv) {
  // Dies with the Python process that started it (argv[1] is its PID): a worker must never
  // outlive the program that asked for it.
  if (argc != 2) {
    std::fprintf(stderr, "alvinn-py-worker: started by the alvinn Python module only\n");
    return 2;
  }
  if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != std::atol(argv[1])) return 6;
  try {
    alvinn::nets::active_isa();  // a bad ALVINN_ISA: every reply says so, as the command does
  } catch (const std::exception& e) {
    alvinn::python::startup_error() = e.what();
  }
  return alvinn::python::serve();
}
