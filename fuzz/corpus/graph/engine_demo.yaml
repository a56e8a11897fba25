# The engine demo: every role of node the core plugin offers, in one graph.
#
#   clock (source) ──ticks──► subsample (parallel) ──kept_ticks──► write_kept  (writer)
#          │                                │
#          │                                └──kept_ticks──► count_kept (collector) ┄┄kept_count┄┄► write_count (writer)
#          └──ticks──► count_all (collector)
#
#   rir run graphs/engine_demo.yaml --set output=/tmp/demo --set ticks=1000
#
# Leaves OUTPUT/kept_ticks.txt ("<tick> <value>" per kept tick),
# OUTPUT/kept_count.txt (ceil(ticks / every), a side value written once) and
# OUTPUT/run_report.json, whose count_all / count_kept nodes carry the
# "packets" counters.
#
# `input` is unused by design: the source is synthetic (core/Ticks reads no
# dataset). The arg is declared so that this graph takes
# `--set input=... --set output=...` like every graph in graphs/ (design §5).
graph: engine_demo
description: Ticks through a stride into a text file, with packet counters.
plugins: [core]
args:
  input: {default: "", doc: "unused: the source is synthetic"}
  output: {default: ../out/engine_demo, doc: "result folder (relative: to graphs/)"}
  ticks: {default: 100, doc: "number of ticks the source emits"}
  every: {default: 10, doc: "keep one tick in every `every`"}
nodes:
  - name: clock
    type: core/Ticks
    outputs: {TICKS: ticks}
    params: {count: "${ticks}", rate_hz: 30}
  - name: subsample
    type: core/Stride
    inputs: {IN: ticks}
    outputs: {OUT: kept_ticks}
    params: {every: "${every}"}
  - name: write_kept
    type: core/WriteText
    inputs: {VALUES: kept_ticks}
    params: {path: "${output}/kept_ticks.txt", with_tick: true}
  - name: count_all
    type: core/CountPackets
    inputs: {IN: ticks}
    outputs: {COUNT: tick_count}
  - name: count_kept
    type: core/CountPackets
    inputs: {IN: kept_ticks}
    outputs: {COUNT: kept_count}
  - name: write_count
    type: core/WriteText
    inputs: {VALUE: kept_count}
    params: {path: "${output}/kept_count.txt"}
