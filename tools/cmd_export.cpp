// `alvinn export --onnx MODEL.alv -o MODEL.onnx`: writes a model file's network as an ONNX
// graph (nets/onnx/onnx_model.h) that any ONNX runtime runs, with the input normalisation in
// the graph and the output layout in its metadata (docs/ONNX.md).

#include <cstdio>
#include <memory>
#include <string>

#include "common/error.h"
#include "nets/model_file.h"
#include "nets/onnx/onnx_model.h"
#include "tools/cli_options.h"
#include "tools/commands.h"

namespace alvinn::tools {
namespace {

struct ExportArgs {
  std::string onnx;
  std::string out;
  bool quiet = false;
};

void run_export(const ExportArgs& args) {
  if (args.onnx.empty()) throw Error("alvinn export", "--onnx: a model file is required");
  const nets::Model model = nets::load_model(args.onnx);
  const bool replacing = claim_output_file(args.out, nets::onnx::kOnnxFileKind);
  nets::onnx::save_onnx(model, args.out);
  if (!args.quiet) {
    std::printf("wrote %s%s: %s, %s head, %d outputs, input %dx%dx%d%s\n", args.out.c_str(),
                replacing ? " (replaced the ONNX file that was there)" : "",
                model.architecture.c_str(), nets::head_name(model.head),
                model.net.output_shape().size(), model.input.channels, model.input.height,
                model.input.width, model.input.per_pixel() ? " (per-pixel normalisation)" : "");
  }
}

}  // namespace

void register_export(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd =
      app.add_subcommand("export", "Export a model file to another format (ONNX: docs/ONNX.md)");
  cmd->add_option("--onnx", args->onnx,
                  "The model file (.alv) to write as ONNX (frames of raw pixels in, the "
                  "network's outputs out, the output layout in the metadata)")
      ->required();
  add_out_option(cmd, args->out, "The ONNX file to write", true, "-o,--out");
  add_quiet_flag(cmd, args->quiet, "No summary line");
  cmd->callback([args]() { run_export(*args); });
}

}  // namespace alvinn::tools
