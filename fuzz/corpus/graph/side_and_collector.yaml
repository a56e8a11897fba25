graph: sums
nodes:
  - {name: numbers, type: test/Numbers, outputs: {OUT: raw}, params: {count: 10}}
  - {name: sum, type: test/Sum, inputs: {IN: raw}, outputs: {TOTAL: total}}
  - {name: negate, type: test/Negate, inputs: {IN: total}, outputs: {OUT: minus}}
  - name: scale
    type: test/Scale
    inputs: {IN: raw, OFFSET: minus}
    outputs: {OUT: shifted}
  - {name: write, type: test/Write, inputs: {IN: shifted}, params: {folder: out}}
