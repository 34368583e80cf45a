# A cell for the KRL-over-vcan DIGIN test (vcan-suite.sh): node 6 is the device simulator's
# strobe-latched encoder (inputs 1-16, strobe on output 8); $DIGIN2 reads it with the strobe.
cell: vcan
robot: {name: R1, model: kr6-2}
plugins:
  - name: can
    type: canopen
    owns:
      in: ["1-16"]
      out: [{range: "1-8", safe: off}]
    params:
      interface: vcan0
      sync_period_ms: 4
      nodes:
        - {id: 6, name: encoder, in: {first: 1, count: 16}, out: {first: 1, count: 8},
           heartbeat_ms: 100, heartbeat_timeout_ms: 400}
  - name: digin
    type: digin
    owns: {digin: [2], drive_out: [8]}
    params:
      channels:
        - {digin: 2, inputs: "1-16", strobe: 8, latch_ms: 250, release_ms: 48}
