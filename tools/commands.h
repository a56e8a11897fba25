#pragma once
// Subcommands of the `rir` command line. Each takes the arguments after its
// own name (argv[0] is the subcommand name) and returns the process exit
// code: 0 success, 1 run failed, 2 usage or validation error. Each prints
// its usage on --help.

namespace rir::cli {

int CmdRun(int argc, char** argv);       // rir_run.cc
int CmdValidate(int argc, char** argv);  // rir_validate.cc
int CmdPlugins(int argc, char** argv);   // rir_plugins.cc
int CmdDescribe(int argc, char** argv);  // rir_describe.cc
int CmdSchema(int argc, char** argv);    // rir_schema.cc
int CmdDot(int argc, char** argv);       // rir_dot.cc
int CmdNewPlugin(int argc, char** argv); // rir_new_plugin.cc
int CmdInfo(int argc, char** argv);      // rir_info.cc (vision layer)
int CmdConvert(int argc, char** argv);   // rir_convert.cc (vision layer)
int CmdSim(int argc, char** argv);       // rir_sim.cc (simulator)
int CmdAnnotate(int argc, char** argv);  // rir_annotate.cc (annotator)
int CmdPlace(int argc, char** argv);     // rir_place.cc (place model)

}  // namespace rir::cli
