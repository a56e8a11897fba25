// The cases of cli_bad_inputs_test (bad_input_cases.h). Each names the
// input it breaks and what the message must say about it.

#include "tests/cli/bad_input_cases.h"

#include <string>

namespace rir::cli_test {
namespace {

using E = FileEdit;

E Write(const std::string& path, const std::string& text) {
  return {E::kWrite, path, text};
}
E Remove(const std::string& path) { return {E::kRemove, path, ""}; }
E TruncateHalf(const std::string& path) { return {E::kTruncateHalf, path, ""}; }
E Symlink(const std::string& path, const std::string& target) {
  return {E::kSymlink, path, target};
}

// A graph of the core plugin with `body` as its node list.
std::string CoreGraph(const std::string& body) {
  return "graph: g\nplugins: [core]\nnodes:\n" + body;
}
const std::string kTicks =
    "  - name: clock\n    type: core/Ticks\n    outputs: {TICKS: ticks}\n"
    "    params: {count: 5}\n";

std::string Nested(int depth) {
  std::string s = "graph: g\nplugins: [core]\nnodes: ";
  for (int i = 0; i < depth; ++i) s += "[";
  for (int i = 0; i < depth; ++i) s += "]";
  return s + "\n";
}

std::string RigWith(const std::string& from, const std::string& to) {
  std::string rig = kGoodRigYaml;
  rig.replace(rig.find(from), from.size(), to);
  return rig;
}

void AddGraphCases(std::vector<BadInputCase>* out) {
  auto graph = [&](const std::string& name, const std::string& text,
                   std::vector<std::string> message) {
    BadInputCase c;
    c.area = "graph";
    c.name = name;
    c.edits = {Write("g.yaml", text)};
    c.args = {"validate", "@/g.yaml"};
    c.message = std::move(message);
    out->push_back(c);
  };
  graph("YAML syntax error", "graph: g\nnodes: [\n  {name: a\n", {"@/g.yaml:"});
  graph("empty file", "", {"@/g.yaml"});
  graph("top level is a list", "- a\n- b\n", {"@/g.yaml"});
  graph("unknown top-level key", CoreGraph(kTicks) + "colour: blue\n",
        {"@/g.yaml:", "colour"});
  graph("unknown node type", CoreGraph("  - name: t\n    type: core/Strid\n"),
        {"@/g.yaml:5:", "core/Stride"});
  graph("unknown parameter",
        CoreGraph(kTicks + "  - name: s\n    type: core/Stride\n"
                           "    inputs: {IN: ticks}\n    params: {evry: 2}\n"),
        {"@/g.yaml:", "evry"});
  graph("parameter of the wrong type",
        CoreGraph("  - name: clock\n    type: core/Ticks\n"
                  "    outputs: {TICKS: ticks}\n    params: {count: many}\n"),
        {"@/g.yaml:7:", "count"});
  graph("parameter out of range",
        CoreGraph("  - name: clock\n    type: core/Ticks\n"
                  "    outputs: {TICKS: ticks}\n    params: {count: -5}\n"),
        {"@/g.yaml:7:", "count"});
  graph("unknown input port",
        CoreGraph(kTicks + "  - name: s\n    type: core/Stride\n"
                           "    inputs: {INPUT: ticks}\n"),
        {"@/g.yaml:", "INPUT"});
  graph("required input not connected",
        CoreGraph(kTicks + "  - name: s\n    type: core/Stride\n"),
        {"@/g.yaml:", "IN"});
  graph("input from a stream nobody makes",
        CoreGraph("  - name: s\n    type: core/Stride\n"
                  "    inputs: {IN: nowhere}\n"),
        {"@/g.yaml:", "nowhere"});
  graph("two nodes of the same name", CoreGraph(kTicks + kTicks),
        {"@/g.yaml:", "clock"});
  graph("a cycle",
        CoreGraph("  - name: a\n    type: core/Stride\n"
                  "    inputs: {IN: y}\n    outputs: {OUT: x}\n"
                  "  - name: b\n    type: core/Stride\n"
                  "    inputs: {IN: x}\n    outputs: {OUT: y}\n"),
        {"@/g.yaml:", "cycle"});
  graph("unknown plugin", "graph: g\nplugins: [nosuchplugin]\nnodes: []\n",
        {"@/g.yaml:", "nosuchplugin"});
  graph("undefined ${arg}",
        CoreGraph("  - name: clock\n    type: core/Ticks\n"
                  "    outputs: {TICKS: ticks}\n"
                  "    params: {count: \"${nosucharg}\"}\n"),
        {"@/g.yaml:", "nosucharg"});
  graph("nesting 5,000 deep", Nested(5000), {"@/g.yaml", "nest"});
  graph("binary garbage", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16),
        {"@/g.yaml"});

  BadInputCase missing;
  missing.area = "graph";
  missing.name = "graph file missing";
  missing.args = {"validate", "@/none.yaml"};
  missing.message = {"@/none.yaml"};
  out->push_back(missing);

  BadInputCase dir;
  dir.area = "graph";
  dir.name = "graph path is a folder";
  dir.edits = {{E::kMkdir, "g.yaml", ""}};
  dir.args = {"validate", "@/g.yaml"};
  dir.message = {"@/g.yaml"};
  out->push_back(dir);

  BadInputCase set;
  set.area = "graph";
  set.name = "--set of an unknown node";
  set.edits = {Write("g.yaml", CoreGraph(kTicks))};
  set.args = {"validate", "@/g.yaml", "--set", "nosuchnode.count=3"};
  set.message = {"nosuchnode"};
  out->push_back(set);

  BadInputCase set_syntax = set;
  set_syntax.name = "--set without '='";
  set_syntax.args = {"validate", "@/g.yaml", "--set", "clock.count"};
  set_syntax.message = {"clock.count"};
  out->push_back(set_syntax);

  BadInputCase set_value = set;
  set_value.name = "--set of a bad value";
  set_value.args = {"run", "@/g.yaml", "--set", "clock.count=lots",
                    "--no-report"};
  set_value.message = {"clock", "count"};
  out->push_back(set_value);
}

void AddDatasetCases(std::vector<BadInputCase>* out) {
  auto seq = [&](const std::string& name, std::vector<FileEdit> edits,
                 std::vector<std::string> message, int exit_code = 1) {
    BadInputCase c;
    c.area = "dataset";
    c.name = name;
    c.needs_sequence = true;
    c.edits = std::move(edits);
    c.args = {"info", "@/seq"};
    c.exit_code = exit_code;
    c.message = std::move(message);
    out->push_back(c);
  };
  seq("frames.txt: a word for a tick", {Write("seq/frames.txt", "0 0\nx 1\n")},
      {"@/seq/frames.txt:2"});
  seq("frames.txt: a tick listed twice",
      {Write("seq/frames.txt", "0 0.0\n1 0.1\n1 0.2\n")},
      {"@/seq/frames.txt:3"});
  seq("frames.txt: time going back",
      {Write("seq/frames.txt", "0 0.2\n1 0.1\n2 0.3\n")},
      {"@/seq/frames.txt:2"});
  seq("frames.txt: missing", {Remove("seq/frames.txt")}, {"@/seq/frames.txt"},
      2);
  seq("frames.txt: a frame without images",
      {Write("seq/frames.txt", "0 0.0\n1 0.1\n2 0.2\n3 0.3\n")},
      {"@/seq/cam0/color/000003.png"});
  seq("groundtruth.txt: 7 columns",
      {Write("seq/groundtruth.txt", "0.0 0 0 0 0 0 1\n")},
      {"@/seq/groundtruth.txt:1"});
  seq("groundtruth.txt: not a unit quaternion",
      {Write("seq/groundtruth.txt", "0.0 0 0 0 0 0 0 0\n")},
      {"@/seq/groundtruth.txt:1"});
  seq("rig.yaml: YAML syntax error", {Write("seq/rig.yaml", "cameras: [\n")},
      {"@/seq/rig.yaml"});
  seq("rig.yaml: no cameras",
      {Write("seq/rig.yaml", "depth_png_scale: 1000\n")},
      {"@/seq/rig.yaml", "cameras"});
  seq("rig.yaml: negative focal length",
      {Write("seq/rig.yaml", RigWith("fx: 14", "fx: -14"))},
      {"@/seq/rig.yaml:", "fx"});
  seq("rig.yaml: width a word",
      {Write("seq/rig.yaml", RigWith("width: 16", "width: wide"))},
      {"@/seq/rig.yaml:", "width"});
  seq("rig.yaml: quaternion of 3 numbers",
      {Write("seq/rig.yaml",
             RigWith("[-0.5, 0.5, -0.5, 0.5]", "[-0.5, 0.5, -0.5]"))},
      {"@/seq/rig.yaml:", "quaternion_xyzw"});
  seq("rig.yaml: camera named '..'",
      {Write("seq/rig.yaml", RigWith("name: cam0", "name: .."))},
      {"@/seq/rig.yaml:", "name"});
  seq("rig.yaml: depth scale 0",
      {Write("seq/rig.yaml",
             RigWith("depth_png_scale: 1000", "depth_png_scale: 0"))},
      {"@/seq/rig.yaml:", "depth_png_scale"});

  // Broken images show up when frames are read: convert reads them all.
  auto conv = [&](const std::string& name, std::vector<FileEdit> edits,
                  std::vector<std::string> message) {
    BadInputCase c;
    c.area = "dataset";
    c.name = name;
    c.needs_sequence = true;
    c.edits = std::move(edits);
    c.args = {"convert", "--quiet", "@/seq", "@/out"};
    c.exit_code = 1;
    c.message = std::move(message);
    c.must_not_exist = {"@/out"};
    out->push_back(c);
  };
  conv("depth PNG cut in half", {TruncateHalf("seq/cam0/depth/000001.png")},
       {"@/seq/cam0/depth/000001.png"});
  conv("colour image of another size",
       {Write("seq/rig.yaml", RigWith("width: 16", "width: 20"))},
       {"@/seq/cam0/color/000000.png"});
  conv("an image that is a text file",
       {Write("seq/cam0/color/000002.png", "not a png\n")},
       {"@/seq/cam0/color/000002.png"});
  conv("an image that links to itself",
       {Symlink("seq/cam0/color/000001.png", "@/seq/cam0/color/000001.png")},
       {"@/seq/cam0/color/000001.png"});

  seq("a sequence whose writer never finished", {Write("seq/.unfinished", "")},
      {"@/seq: an unfinished rig sequence"});

  BadInputCase missing;
  missing.area = "dataset";
  missing.name = "no such folder";
  missing.args = {"info", "@/nothing"};
  missing.message = {"@/nothing: no such dataset folder"};
  out->push_back(missing);

  BadInputCase unknown;
  unknown.area = "dataset";
  unknown.name = "a folder of no known format";
  unknown.edits = {Write("data/notes.txt", "hello\n")};
  unknown.args = {"info", "@/data"};
  unknown.exit_code = 1;
  unknown.message = {"@/data: not a known dataset folder"};
  out->push_back(unknown);

  BadInputCase exists;
  exists.area = "dataset";
  exists.name = "convert onto an existing sequence";
  exists.needs_sequence = true;
  exists.edits = {Write("out/rig.yaml", kGoodRigYaml)};
  exists.args = {"convert", "--quiet", "@/seq", "@/out"};
  exists.exit_code = 1;
  exists.message = {"@/out", "overwrite"};
  out->push_back(exists);

  BadInputCase stride;
  stride.area = "dataset";
  stride.name = "convert --stride 0";
  stride.needs_sequence = true;
  stride.args = {"convert", "--stride", "0", "@/seq", "@/out"};
  stride.message = {"stride"};
  stride.must_not_exist = {"@/out"};
  out->push_back(stride);
}

void AddPlaceCases(std::vector<BadInputCase>* out) {
  const std::string room =
      "place: p\nrooms:\n  - name: r\n"
      "    polygon_m: [[0, 0], [3, 0], [3, 3], [0, 3]]\n";
  auto place = [&](const std::string& name, const std::string& text,
                   std::vector<std::string> message) {
    BadInputCase c;
    c.area = "place";
    c.name = name;
    c.edits = {Write("p.yaml", text)};
    c.args = {"sim",          "@/p.yaml", "--phase", "train",
              "--resolution", "32x24",    "--out",   "@/out"};
    c.exit_code = 2;
    c.message = std::move(message);
    c.must_not_exist = {"@/out/frames.txt"};
    out->push_back(c);
  };
  place("unknown key", room + "colour: red\n", {"@/p.yaml:", "colour"});
  place("unknown model",
        room + "objects:\n  - {id: a, model: dragon, pose: {xy_m: [1, 1]}}\n",
        {"@/p.yaml:", "dragon"});
  place("object outside every room",
        room + "objects:\n  - {id: a, model: box, pose: {xy_m: [9, 9]}}\n",
        {"@/p.yaml:", "a"});
  place("two objects in one spot",
        room +
            "objects:\n  - {id: a, model: box, pose: {xy_m: [1, 1]}}\n"
            "  - {id: b, model: box, pose: {xy_m: [1, 1]}}\n",
        {"@/p.yaml:"});
  place("self-intersecting room",
        "place: p\nrooms:\n  - name: r\n"
        "    polygon_m: [[0, 0], [3, 3], [3, 0], [0, 3]]\n",
        {"@/p.yaml:", "polygon"});
  place("a test change of an unknown id",
        room +
            "objects:\n  - {id: a, model: box, pose: {xy_m: [1, 1]}}\n"
            "test_changes:\n  removed: [zebra]\n",
        {"@/p.yaml:", "zebra"});
  place("YAML syntax error", "place: p\nrooms: [\n", {"@/p.yaml"});

  BadInputCase name;
  name.area = "place";
  name.name = "unknown built-in place";
  name.args = {"sim", "atlantis", "--phase", "train", "--out", "@/out"};
  name.message = {"atlantis"};
  name.must_not_exist = {"@/out"};
  out->push_back(name);

  BadInputCase resolution = name;
  resolution.name = "bad --resolution";
  resolution.args = {"sim", "demo", "--resolution", "wide", "--out", "@/out"};
  resolution.message = {"resolution"};
  out->push_back(resolution);

  BadInputCase phase = name;
  phase.name = "bad --phase";
  phase.args = {"sim", "demo", "--phase", "lunch", "--out", "@/out"};
  phase.message = {"lunch"};
  out->push_back(phase);
}

void AddAnnotateCases(std::vector<BadInputCase>* out) {
  auto serve = [&](const std::string& name, const std::string& manifest,
                   std::vector<std::string> message) {
    BadInputCase c;
    c.area = "annotate";
    c.name = name;
    c.edits = {Write("b/tasks.json", manifest)};
    c.args = {"annotate", "serve", "--port", "0", "@/b"};
    c.exit_code = 1;
    c.message = std::move(message);
    out->push_back(c);
  };
  const std::string head =
      "{\"format\": \"rir.annotation_bundle\", \"version\": 1, "
      "\"cameras\": [\"cam0\"], \"categories\": [], \"tasks\": [";
  serve("tasks.json is not JSON", "{\"format\": ", {"@/b/tasks.json"});
  serve("tasks.json of another version",
        "{\"format\": \"rir.annotation_bundle\", \"version\": 9, "
        "\"tasks\": []}",
        {"@/b/tasks.json", "version"});
  serve("a task id with '..'",
        head +
            "{\"id\": \"../x\", \"camera\": \"cam0\", \"tick\": 0, "
            "\"width\": 4, \"height\": 3, \"image\": \"tasks/x.png\", "
            "\"annotation\": \"tasks/x.json\"}]}",
        {"@/b/tasks.json", "id"});
  serve("an image path leading out",
        head +
            "{\"id\": \"cam0_000000\", \"camera\": \"cam0\", \"tick\": 0, "
            "\"width\": 4, \"height\": 3, \"image\": \"../../etc/passwd\", "
            "\"annotation\": \"tasks/x.json\"}]}",
        {"@/b/tasks.json", "image"});

  BadInputCase none;
  none.area = "annotate";
  none.name = "serve a folder without a bundle";
  none.edits = {Write("b/notes.txt", "x\n")};
  none.args = {"annotate", "serve", "--port", "0", "@/b"};
  none.exit_code = 1;
  none.message = {"@/b"};
  out->push_back(none);

  BadInputCase place;
  place.area = "annotate";
  place.name = "export of a folder that is no place";
  place.edits = {Write("p/notes.txt", "x\n")};
  place.args = {"annotate", "export", "@/p", "--out", "@/bundle"};
  place.exit_code = 1;
  place.message = {"@/p"};
  place.must_not_exist = {"@/bundle"};
  out->push_back(place);

  BadInputCase frames;
  frames.area = "annotate";
  frames.name = "export --frames of a bad view";
  frames.needs_sequence = true;
  frames.args = {"annotate", "export", "@/seq",   "--frames",
                 "cam0:x",   "--out",  "@/bundle"};
  frames.message = {"cam0:x"};
  frames.must_not_exist = {"@/bundle"};
  out->push_back(frames);
}

void AddCliCases(std::vector<BadInputCase>* out) {
  BadInputCase command;
  command.area = "cli";
  command.name = "unknown command";
  command.args = {"frobnicate"};
  command.message = {"unknown command 'frobnicate'"};
  out->push_back(command);

  BadInputCase option = command;
  option.name = "unknown option";
  option.args = {"run", "--no-such-option"};
  option.message = {"unknown option --no-such-option"};
  out->push_back(option);

  BadInputCase threads = command;
  threads.name = "--threads of a word";
  threads.edits = {Write("g.yaml", CoreGraph(kTicks))};
  threads.args = {"run", "@/g.yaml", "--threads", "zero"};
  threads.message = {"--threads zero"};
  out->push_back(threads);

  BadInputCase output = command;
  output.name = "output folder under a regular file";
  output.edits = {
      Write("file", "a file\n"),
      Write("g.yaml",
            CoreGraph(kTicks + "  - name: save\n    type: core/WriteText\n"
                               "    inputs: {VALUES: ticks}\n"
                               "    params: {path: \"@/file/sub/t.txt\"}\n"))};
  output.args = {"run", "@/g.yaml", "--no-report"};
  output.message = {"node 'save' param path", "@/file is a file, not a folder"};
  out->push_back(output);

  BadInputCase describe = command;
  describe.name = "describe an unknown node type";
  describe.args = {"describe", "core/Tiks"};
  describe.message = {"core/Ticks"};
  out->push_back(describe);
}

}  // namespace

std::vector<BadInputCase> AllBadInputCases() {
  std::vector<BadInputCase> cases;
  AddGraphCases(&cases);
  AddDatasetCases(&cases);
  AddPlaceCases(&cases);
  AddAnnotateCases(&cases);
  AddCliCases(&cases);
  return cases;
}

}  // namespace rir::cli_test
