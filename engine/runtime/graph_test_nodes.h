#pragma once
// Small node types for the graph parser and validator tests, registered into
// a local NodeRegistry (never the global one).

#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "engine/runtime/graph.h"
#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"

namespace rir::testing {

// Source: count numbers start, start+1, ...
class Numbers : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Numbers", "Emits count numbers.");
    c.Output(StreamPort<double>("OUT", "numbers"));
    c.params.Int("count", 3, "numbers to emit").Range(0, 1000);
    c.params.Double("start", 0.0, "first number");
    return c;
  }
  Status Process(NodeContext& ctx) override {
    if (ctx.tick() >= ctx.params().GetInt("count")) return Status::Stop();
    return ctx.Emit("OUT", ctx.params().GetDouble("start") +
                               static_cast<double>(ctx.tick()));
  }
};

// Stream: multiplies or adds.
class Scale : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Scale", "Scales numbers.");
    c.Input(StreamPort<double>("IN", "numbers"));
    c.Input(SidePort<double>("OFFSET", "added to every result").Optional());
    c.Output(StreamPort<double>("OUT", "scaled numbers"));
    c.params.Double("factor", 2.0, "multiplier").Min(0.0);
    c.params.Enum("mode", "mul", {"mul", "add"}, "operation");
    c.concurrency = Concurrency::kParallel;
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const double* x, ctx.Input<double>("IN"));
    const double f = ctx.params().GetDouble("factor");
    double y = ctx.params().GetString("mode") == "mul" ? *x * f : *x + f;
    if (ctx.IsConnected("OFFSET")) {
      RIR_ASSIGN_OR_RETURN(const double* offset, ctx.Input<double>("OFFSET"));
      y += *offset;
    }
    return ctx.Emit("OUT", y);
  }
};

// Stream of text: a type that does not match numbers.
class Upper : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Upper", "Upper-cases text.");
    c.Input(StreamPort<std::string>("TEXT", "text"));
    c.Output(StreamPort<std::string>("OUT", "upper-case text"));
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const std::string* s, ctx.Input<std::string>("TEXT"));
    std::string out = *s;
    for (char& ch : out) ch = static_cast<char>(std::toupper(ch));
    return ctx.Emit("OUT", out);
  }
};

// Collector: the sum of a whole stream, as a side value.
class Sum : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Sum", "Sums a whole stream.");
    c.Input(StreamPort<double>("IN", "numbers").Collect());
    c.Output(SidePort<double>("TOTAL", "their sum"));
    return c;
  }
  Status Process(NodeContext& ctx) override {
    double total = 0.0;
    for (const Packet& p : ctx.Collected("IN")) {
      RIR_ASSIGN_OR_RETURN(const double* x, p.Get<double>());
      total += *x;
    }
    return ctx.Emit("TOTAL", total);
  }
};

// Side node: negates a side value.
class Negate : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Negate", "Negates a side value.");
    c.Input(SidePort<double>("IN", "a number"));
    c.Output(SidePort<double>("OUT", "minus that number"));
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const double* x, ctx.Input<double>("IN"));
    return ctx.Emit("OUT", -*x);
  }
};

// Sink of any stream, writing to a folder.
class Write : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Write", "Counts packets of any type.");
    c.Input(AnyStreamPort("IN", "anything"));
    c.params.Path("folder", "", "output folder").Required();
    c.params.NumberList("weights", {1.0}, "per-field weights").Min(0.0);
    c.params.StringList("tags", {}, "labels");
    c.params.Bool("verbose", false, "print every packet");
    return c;
  }
  Status Process(NodeContext& ctx) override {
    ctx.AddCounter("packets", 1.0);
    return Status::Ok();
  }
};

inline void RegisterTestNodes(NodeRegistry* registry) {
  for (Status s : {registry->Register<Numbers>(), registry->Register<Scale>(),
                   registry->Register<Upper>(), registry->Register<Sum>(),
                   registry->Register<Negate>(), registry->Register<Write>()}) {
    if (!s.ok()) std::abort();
  }
}

}  // namespace rir::testing
