# Inside the VM (tools/vm/run-vcan-test.sh): the static daemon sends to vcan0, fed by a
# static UDP sender at the single-return rate; a static reader checks the status frames.
lidarwxd_static --can vcan0 --udp 127.0.0.1:2368 --return-mode strongest --max-runtime-s 9 --quiet 2>daemon.err &
daemon=$!
sleep 0.5
can_status_reader vcan0 6 20 &
reader=$!
udp_payload_sender einride_strongest_400pkts.bin 127.0.0.1 2368 754 7
wait $reader
rc=$?
kill -TERM $daemon
wait $daemon
echo "daemon exit $?"
cat daemon.err
grep -q '^lidarwxd: can vcan0: queued=[1-9]' daemon.err || rc=1
exit $rc
