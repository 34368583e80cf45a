# Test cell of the dashboard's browser test against the real `krcell serve` (tests/dashboard,
# e2e_serve.mjs). The test copies this folder to a temporary directory and sets the DDS domain
# there, so the cell's data-list persistence never writes into the source tree.
cell: dashtest
robot:
  name: R1
  model: kr6-2
  program: DASH
  start_axes: [0, -90, 90, 0, 0, 0]
robot_dir: R1
dds:
  domain: 0                        # replaced by the test
  localhost_only: true
  publish_rate_hz: 0               # every IPO tick (83 Hz)
  ros2_mirrors: false
plugins:
  - name: sim
    type: sim
    owns:
      in: ["1-1024"]
      out: ["1-1024"]
      anin: ["1-32"]
      anout: ["1-32"]
    params:
      loopback:                    # $OUT[5] appears on $IN[21]
        - {from_out: "5", to_in: "21", delay_ms: 24}
      generators:
        - {anin: 1, kind: sine, amplitude: 0.5, frequency_hz: 0.5}
