# Example `dds:` section for a cell config (configs/cells/*.yaml). Reference: docs/dds.md.
dds:
  domain: 0                      # DDS domain, 0..232
  robot: robot                   # topics krcell/<cell>/<robot>/...; cell defaults to the cell name
  publish_rate_hz: 0             # 0 = every IPO tick
  ros2_mirrors: true             # rt/<cell>/<robot>/joint_states and tcp_pose
  # qos_profile: ../dds/krcell-qos.xml
  # discovery_server: 127.0.0.1:11811
  # localhost_only: true
  # publisher_rt_priority: 10
  # security: {dir: /etc/krcell/security, identity: cell}
