#pragma once
// Checks, before a graph runs, that every output it names can be written:
// the kPath parameters its node types declare as outputs
// (ParamSpec::Builder::OutputFile / OutputFolder) and whatever else the
// caller writes (the graph's `output` folder, the run report, a trace).
// Without it an unwritable folder would be found by the writer node at the
// end of the run, after all the computing.
//
//   std::vector<OutputPath> outputs = GraphOutputPaths(graph);
//   outputs.push_back({"the run report (--report)", report_path, false});
//   RIR_RETURN_IF_ERROR(CheckOutputPaths(outputs));
//
// A path passes when it can be created: it exists as the right kind (a
// folder for a folder, a non-folder for a file) or not at all, and the
// folder that would hold the new files — the path itself for an existing
// output folder, else its nearest existing ancestor — is a folder in which
// a probe file can be created and removed. Nothing else is created, so a
// run that fails later leaves no empty output folders behind.

#include <string>
#include <vector>

#include "engine/runtime/graph.h"
#include "engine/runtime/status.h"

namespace rir {

struct OutputPath {
  std::string where;  // what names it: "node 'save' param path"
  std::string path;   // as the writer will use it; "" = not written
  bool folder = false;
};

// The non-empty output parameters of `graph`'s nodes, in node order.
std::vector<OutputPath> GraphOutputPaths(const ValidatedGraph& graph);

// OK when `path` can be written; otherwise kFailedPrecondition saying why
// ("/tmp/f is a file, not a folder", "cannot create files in /proc: ...").
Status CheckOutputPath(const std::string& path, bool folder);

// Checks every entry; kFailedPrecondition listing each failure as
// "<where>: <path>: <why>", one per line, or OK.
Status CheckOutputPaths(const std::vector<OutputPath>& outputs);

}  // namespace rir
