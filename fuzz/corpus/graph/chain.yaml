graph: demo
description: Numbers, scaled.
plugins: [test]
args:
  count: {default: 4, doc: "how many"}
  out: results
nodes:
  - name: numbers
    type: test/Numbers
    outputs: {OUT: raw}
    params: {count: "${count}", start: 1.5}
  - name: scale
    type: test/Scale
    inputs: {IN: raw}
    outputs: {OUT: scaled}
    params:
      factor: 3
      mode: add
    on_error: drop_tick
  - name: write
    type: test/Write
    inputs: {IN: scaled}
    params: {folder: "${out}/numbers", weights: [1, 2.5], tags: [a, "b c"], verbose: true}
