type: test/Scale
inputs: {IN: raw}
outputs: {OUT: scaled}
params: {factor: 0.5}
