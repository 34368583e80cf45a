#!/usr/bin/env bash
# run-vcan.sh [--timeout S] CMD...: run CMD directly when this machine has an up vcan0
# (AF_CAN present), otherwise inside a VM with a real CAN stack through run-in-vm.sh.
set -u
here="$(cd "$(dirname "$0")" && pwd)"
ifname="${KRCELL_VCAN_IF:-vcan0}"
timeout=150
if [[ "${1:-}" == "--timeout" ]]; then
  timeout="$2"
  shift 2
fi
if [[ -e "/sys/class/net/$ifname" ]] && ip link show "$ifname" 2>/dev/null | grep -q '[<,]UP[,>]'; then
  exec "$@"
fi
exec "$here/run-in-vm.sh" --timeout "$timeout" "$@"
