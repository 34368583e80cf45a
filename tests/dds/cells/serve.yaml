# Test cell of tests/dds/dds_serve_test.cpp: `krcell serve --config serve.yaml`. The test copies
# this folder into a temporary directory (persistence writes the .DAT files there) and sets the
# DDS domain per test (domain: 0 below is replaced). System/$CONFIG.DAT is copied from
# controller/krl-system at test time.
cell: servetest
robot:
  name: R1
  model: kr6-2
  program: SERVE_T
robot_dir: R1
dds:
  domain: 0
  localhost_only: true
  publish_rate_hz: 0
hotedit:
  limits: {x: 10, y: 10, z: 10, a: 5, b: 5, c: 5}
plugins:
  - name: sim
    type: sim
    owns:
      in: ["1-1024"]
      out: ["1-1024"]
      anin: ["1-32"]
      anout: ["1-32"]
