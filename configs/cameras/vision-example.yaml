# Example vision configuration (the same keys work as the `vision:` section of a cell file).
# Used with the simulated camera; `krcell-vision render --out DIR` writes a matching image set.
vision:
  camera: sim-1280x960.yaml        # OpenCV calibration file, relative to this file
  detector: {family: tag36h11, decimate: 2, sigma: 0, threads: 1, refine_edges: true}
  placement:                       # camera frame in $WORLD (x right, y down, z out of the lens)
    mode: fixed
    pose: {x: 0, y: 0, z: 1000, a: 0, b: 0, c: 180}   # 1 m above the table, looking down
  bases:
    - base: 1                      # BASE_DATA[1]
      board:                       # tag poses in the base frame (KRL FRAME, mm / deg)
        family: tag36h11
        tags:
          - {id: 0, size: 100, pose: {x: -125, y: 125}}
          - {id: 1, size: 100, pose: {x: 125, y: 125}}
          - {id: 2, size: 100, pose: {x: -125, y: -125}}
          - {id: 3, size: 100, pose: {x: 125, y: -125}}
      limits:
        max_rms_px: 1.0            # RMS reprojection error over all used corners
        outlier_px: 2.0            # per-tag residual above which a tag is rejected
        min_tags: 2
        max_position_sigma_mm: 1.0 # 1-sigma uncertainty limits
        max_rotation_sigma_deg: 0.2
  tracking: {base: 1, full_scale_mm: 10, latency_ms: 0, max_gap_s: 0.5}
  # Where `krcell calibrate --camera`, VISION_CALIB_BASE and the vision plugin take images from:
  # {sequence: DIR} (images + timestamps.txt), {video: FILE} or {camera: /dev/video0}.
  # source: {camera: /dev/video0, fps: 30, calibration_frames: 3}
  # The $CONFIG.DAT whose BASE_DATA[n] an accepted calibration writes; in a cell file the
  # top-level `robot_dir: <KRL tree>` gives <robot_dir>/System/$CONFIG.DAT instead.
  # config_dat: ../cells/demo/R1/System/$CONFIG.DAT
