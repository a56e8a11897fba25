// rir: the command line of the engine. Dispatches `rir <command> ...` to one
// CmdX function per subcommand (tools/commands.h).
//
// info, convert and sim are written by other parts of the project (vision
// layer, simulator) and may not exist yet in a given checkout. They are
// declared weak here: when their rir_<command>.cc is in tools/ (the
// CMakeLists globs it) the strong definition is linked in; when it is not,
// the symbol is null and the command reports that it is not built, instead
// of the whole `rir` binary failing to link. No edit of this file is needed
// when such a file lands.

#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
int CmdInfo(int argc, char** argv) __attribute__((weak));
int CmdConvert(int argc, char** argv) __attribute__((weak));
int CmdSim(int argc, char** argv) __attribute__((weak));
int CmdAnnotate(int argc, char** argv) __attribute__((weak));
int CmdPlace(int argc, char** argv) __attribute__((weak));
}  // namespace rir::cli

namespace {

using CommandFn = int (*)(int, char**);

struct Command {
  const char* name;
  CommandFn fn;  // null when the command's source file is not in this build
  const char* summary;
};

const Command* Commands(size_t* count) {
  using namespace rir::cli;
  static const Command kCommands[] = {
      {"run", &CmdRun, "run a graph file"},
      {"validate", &CmdValidate, "check graph files without running them"},
      {"plugins", &CmdPlugins, "list plugin libraries and their node types"},
      {"describe", &CmdDescribe, "ports and parameters of a node type"},
      {"schema", &CmdSchema, "generate or check the JSON Schemas"},
      {"dot", &CmdDot, "print a graph in Graphviz DOT"},
      {"new-plugin", &CmdNewPlugin, "scaffold a plugin or a node"},
      {"info", CmdInfo, "summarise a dataset folder"},
      {"convert", CmdConvert, "convert a dataset to a rig sequence"},
      {"sim", CmdSim, "simulate a place and render rig sequences"},
      {"annotate", CmdAnnotate, "export annotation tasks, serve the annotator"},
      {"place", CmdPlace, "what a place directory holds; export its objects"},
  };
  *count = sizeof(kCommands) / sizeof(kCommands[0]);
  return kCommands;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: rir <command> [args...]\n\n"
               "rir runs processing graphs of plugin nodes (Robot In a "
               "Room).\n\ncommands:\n");
  size_t n = 0;
  const Command* commands = Commands(&n);
  for (size_t i = 0; i < n; ++i) {
    std::fprintf(out, "  %-11s %s%s\n", commands[i].name, commands[i].summary,
                 commands[i].fn == nullptr ? " (not in this build)" : "");
  }
  std::fprintf(out,
               "\n`rir <command> --help` describes a command. Exit codes: 0 "
               "success, 1 run failed,\n2 usage or validation error.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return rir::cli::kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "-h" || name == "--help" || name == "help") {
    PrintUsage(stdout);
    return rir::cli::kExitOk;
  }
  size_t n = 0;
  const Command* commands = Commands(&n);
  for (size_t i = 0; i < n; ++i) {
    if (name != commands[i].name) continue;
    if (commands[i].fn == nullptr) {
      std::fprintf(stderr,
                   "rir: command '%s' is not part of this build "
                   "(tools/rir_%s.cc missing)\n",
                   name.c_str(), name.c_str());
      return rir::cli::kExitUsage;
    }
    try {
      return commands[i].fn(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      // Commands report errors as statuses; an escaping exception is a bug,
      // but the user still deserves a message rather than an abort.
      std::fprintf(stderr, "rir %s: internal error: %s\n", name.c_str(),
                   e.what());
      return rir::cli::kExitRunFailed;
    }
  }
  std::fprintf(stderr, "rir: unknown command '%s'\n\n", name.c_str());
  PrintUsage(stderr);
  return rir::cli::kExitUsage;
}
