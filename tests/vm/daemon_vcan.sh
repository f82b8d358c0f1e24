# Inside the VM (tools/scripts/vm/run-vcan-test.sh): the static daemon sends to vcan0, fed by a
# static UDP sender at the single-return rate; a static reader checks the status frames.
# Then vcan0 goes down for a second: the CAN output fails (ENETDOWN), the candump log beside
# it goes on and carries diagnostics page 5 OutputFaults bit 0; one line when it starts
# failing, one when it works again (docs/daemon.md, "Failing outputs").
lidarwxd_static --can vcan0 --candump-log /tmp/vcan.log --udp 127.0.0.1:2368 --return-mode strongest --max-runtime-s 40 --quiet 2>daemon.err &
daemon=$!
sleep 0.5
can_status_reader vcan0 6 20 &
reader=$!
udp_payload_sender einride_strongest_400pkts.bin 127.0.0.1 2368 754 7
wait $reader
rc=$?
ip link set vcan0 down
sleep 1.5
ip link set vcan0 up
sleep 1
kill -TERM $daemon
wait $daemon
echo "daemon exit $?"
cat daemon.err
grep -q '^lidarwxd: can vcan0: queued=[1-9]' daemon.err || rc=1
[ "$(grep -c 'can vcan0: output failing' daemon.err)" = 1 ] || { echo "FAIL: one 'output failing' line"; rc=1; }
grep -q 'can vcan0: output working again' daemon.err || { echo "FAIL: 'working again' line"; rc=1; }
# Page 5 (byte 2 = 05) with OutputFaults (byte 7) bit 0 set, in the log written meanwhile.
faulted=$(grep -cE ' 5A1#[0-9A-F]{4}05[0-9A-F]{8}0[13]$' /tmp/vcan.log)
echo "page 5 frames with OutputFaults bit 0 in the log: $faulted"
[ "$faulted" -ge 1 ] || rc=1
exit $rc
