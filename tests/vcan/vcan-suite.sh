#!/usr/bin/env bash
# vcan-suite.sh TEST_BINARY SIM_BINARY [PLUGIN_TEST_BINARY]
# Runs on a machine with AF_CAN and an up vcan0 (normally inside run-in-vm.sh): starts candump
# and the device simulator (node 5), runs the master tests; then (with PLUGIN_TEST_BINARY)
# starts two more simulators (node 6: transparent strobe-latched encoder logging its latches,
# node 7: looped-back I/O with event PDOs) and runs the plugin tests (io::PluginHost with the
# canopen and digin plugins); stops everything, then cross-checks the candump log for the
# frames the master must have sent. Exit code 0 only if everything passed.
set -u
test_bin="$1"
sim_bin="$2"
plugin_bin="${3:-}"
krcell_bin="${4:-}"  # with it: a KRL program reads $DIGIN2 through `krcell run --config`
here="$(cd "$(dirname "$0")" && pwd)"
ifname="${KRCELL_VCAN_IF:-vcan0}"
node="${KRCELL_VCAN_NODE:-5}"
work="$(mktemp -d /tmp/krcell-vcan.XXXXXX)"
rc=0

candump -L -r 8388608 "$ifname" >"$work/candump.log" 2>"$work/candump.err" &
candump_pid=$!
# Wait (bounded) until candump really listens: send a marker on an unused COB-ID until it shows.
for _ in $(seq 100); do
  cansend "$ifname" 7FF#4B52
  grep -q "7FF#4B52" "$work/candump.log" && break
  sleep 0.05
done
"$sim_bin" --interface "$ifname" --node "$node" --di 8 --do 8 --ai 2 --ao 2 \
  >"$work/sim.log" 2>&1 &
sim_pid=$!

"$test_bin" --gtest_color=no || rc=1

if [[ -n "$plugin_bin" ]]; then
  : >"$work/latch.log"
  "$sim_bin" --interface "$ifname" --node 6 --di 16 --do 8 --ai 0 --ao 0 --no-loopback \
    --encoder 7,0,16,1000 --transparent --latch-log "$work/latch.log" >"$work/sim6.log" 2>&1 &
  sim6_pid=$!
  "$sim_bin" --interface "$ifname" --node 7 --di 8 --do 8 --ai 0 --ao 0 >"$work/sim7.log" 2>&1 &
  sim7_pid=$!
  KRCELL_VCAN_LATCH_LOG="$work/latch.log" "$plugin_bin" --gtest_color=no || rc=1
  if [[ -n "$krcell_bin" ]]; then
    # Real time (the device simulator runs in real time); the program ends by itself.
    if "$krcell_bin" run --no-persist --dump json --max-time 60 \
        --config "$here/krl/digin_cell.yaml" "$here/krl/DIGINREAD.SRC" >"$work/krl.json" \
        2>"$work/krl.err"; then
      python3 "$here/krl/check_digin.py" "$work/krl.json" "$work/latch.log" || rc=1
    else
      echo "krl digin: krcell run failed:"; sed 's/^/  krcell: /' "$work/krl.err"; rc=1
    fi
  fi
  kill "$sim6_pid" "$sim7_pid" 2>/dev/null
  wait "$sim6_pid" "$sim7_pid" 2>/dev/null
  echo "encoder latches logged: $(wc -l <"$work/latch.log")"
fi

kill "$sim_pid" 2>/dev/null
wait "$sim_pid" 2>/dev/null
# candump may lag behind in the emulated VM: stop it only when it has logged an end marker.
cansend "$ifname" 7FF#454E44
for _ in $(seq 600); do
  grep -q "7FF#454E44" "$work/candump.log" && break
  sleep 0.05
done
kill "$candump_pid" 2>/dev/null
wait "$candump_pid" 2>/dev/null

check() {  # check DESCRIPTION REGEX
  if grep -Eq " $ifname $2" "$work/candump.log"; then
    echo "candump: ok     $1"
  else
    echo "candump: FAILED $1 (no frame matching '$2')"
    rc=1
  fi
}
cob() { printf '%03X' $(($1 + node)); }
n=$(printf '%02X' "$node")
check "NMT reset communication (all nodes)" "000#8200$"
check "boot-up of node $node" "$(cob 0x700)#00$"
check "NMT start node $node" "000#01$n$"
check "SYNC" "080#$"
check "RPDO1 to node $node" "$(cob 0x200)#5A$"
check "RPDO2 to node $node (analog outputs)" "$(cob 0x300)#00200"
check "TPDO1 from node $node" "$(cob 0x180)#5A$"
check "TPDO1 sent with cansend" "$(cob 0x180)#C3$"
check "SDO request to node $node" "$(cob 0x600)#"
check "SDO block download initiate to node $node" "$(cob 0x600)#C6012000D0070000$"
check "SDO block upload initiate to node $node" "$(cob 0x600)#A401200020000000$"
check "EMCY from node $node" "$(cob 0x080)#3081"
if [[ -n "$plugin_bin" ]]; then
  check "NMT start node 6 (plugin)" "000#0106$"
  check "strobe: RPDO1 to node 6 with output bit 7" "206#[89A-F][0-9A-F]$"
  check "encoder TPDO1 from node 6" "186#[0-9A-F]{4}$"
  check "RPDO1 to node 7 (\$OUT[9..16] = 0x5A)" "207#5A$"
  check "NMT enter pre-operational at deactivate" "000#8000$"
fi
echo "candump: $(wc -l <"$work/candump.log") frames logged, sim log:"
sed 's/^/  sim: /' "$work/sim.log"
[[ -n "$plugin_bin" ]] && sed 's/^/  sim6: /' "$work/sim6.log" && sed 's/^/  sim7: /' "$work/sim7.log"
if [[ $rc -ne 0 ]]; then
  echo "vcan suite FAILED; candump log kept in $work"
else
  rm -rf "$work"
fi
exit $rc
