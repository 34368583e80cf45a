# Demo cell: everything simulated, no hardware. `krcell serve --config configs/cells/demo.yaml`
# runs it. References: docs/cli.md (cell, robot, robot_dir), docs/plugins.md (plugins),
# docs/dds.md (dds), docs/vision.md (vision).
cell: demo
robot:
  name: R1
  model: kr6-2
  program: DEMO
robot_dir: demo/R1                # like KRC:\R1: Program/, System/$CONFIG.DAT
dds:
  domain: 0
  robot: R1
  publish_rate_hz: 0              # every IPO tick
  ros2_mirrors: true
plugins:
  - name: sim
    type: sim
    owns:
      in: ["1-1024"]
      out: [{range: "1-16", safe: off}, "17-1024"]
      anin: ["1-32"]
      anout: [{range: "1", safe: 0.0}, "2-32"]
    params:
      loopback:                     # $OUT[1..16] appear on $IN[17..32] two IPO cycles later
        - {from_out: "1-16", to_in: "17-32", delay_ms: 24}
      script:                       # t: robot time in seconds
        - {t: 1.0, in: 1, value: true}
        - {t: 5.0, in: 1, value: false}
      generators:
        - {anin: 1, kind: sine, amplitude: 0.5, frequency_hz: 0.5}
        - {anin: 2, kind: ramp, from: -1.0, to: 1.0, duration_s: 10, repeat: true}
        - {anin: 3, kind: noise, amplitude: 0.05, seed: 1}
        - {anin: 4, kind: constant, value: 0.25}
      analog_loopback:
        - {from_anout: 1, to_anin: 5}
      encoders:                     # a latched rotary encoder behind $STROBE3 = $OUT[1000]
        - {strobe: 1000, inputs: "1000-1011", level: true, latch_delay_ms: 2, counts_per_s: 500}
  - name: digin
    type: digin
    owns: {digin: [3], drive_out: [1000]}
    params:
      channels:                     # SIGNAL $DIGIN3 $IN[1000] TO $IN[1011], $STROBE3 $OUT[1000]
        - {digin: 3, inputs: "1000-1011", code: unsigned, strobe: 1000, strobe_level: true,
           latch_ms: 12}
  - name: vision                  # calibration only (no `channels`): offers the KRL function
    type: vision                  # STATUS = VISION_CALIB_BASE(3) from the `vision:` section
vision:                           # docs/vision.md
  camera: demo/vision/camera.yaml  # the simulated 1280 x 960 camera (= configs/cameras/sim-*)
  detector: {family: tag36h11, decimate: 2, sigma: 0, threads: 1, refine_edges: true}
  placement:                      # fixed camera 1 m above the workpiece table, looking down
    mode: fixed
    pose: {x: 850, y: 320, z: 1000, a: 0, b: 0, c: 180}
  bases:
    - base: 3                     # BASE_DATA[3]: the workpiece (truth in demo/vision/truth.yaml)
      board:
        family: tag36h11
        tags:
          - {id: 0, size: 100, pose: {x: -125, y: 125}}
          - {id: 1, size: 100, pose: {x: 125, y: 125}}
          - {id: 2, size: 100, pose: {x: -125, y: -125}}
          - {id: 3, size: 100, pose: {x: 125, y: -125}}
      limits: {max_rms_px: 1.0, outlier_px: 2.0, min_tags: 2, max_position_sigma_mm: 1.0,
               max_rotation_sigma_deg: 0.2}
  # Recorded images (krcell-vision render --demo-cell); a real cell: {camera: /dev/video0}.
  source: {sequence: demo/vision, calibration_frames: 2}
