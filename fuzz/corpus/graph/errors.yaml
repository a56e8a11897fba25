graph: broken
nodes:
  - name: a
    type: test/Scale
    inputs: {IN: b_out}
    outputs: {OUT: a_out}
  - name: b
    type: test/Scale
    inputs: {IN: a_out}
    outputs: {OUT: b_out}
    params: {factor: -1, mode: div}
  - name: text
    type: test/Upper
    inputs: {TEXT: a_out}
  - name: a
    type: test/Nmbers
    params: {cuont: 3}
