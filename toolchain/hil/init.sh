#!/bin/sh
# /init of the HIL VM (busybox sh), laid in by toolchain/hil/vm.sh. Brings vcan0 up, runs
# /erm/guest_command (from the small second cpio vm.sh appends) in /erm/repo, sends /erm/out
# back over ttyS1 and powers off. Protocol: see vm.sh.
/bin/busybox --install -s  # the applet links; keeps what is there (iproute2's /sbin/ip)
export PATH=/erm/bin:/bin:/sbin:/usr/bin:/usr/sbin HOME=/tmp
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/shm /dev/pts
mount -t tmpfs -o mode=1777 tmpfs /dev/shm  # shm_open (the camera channel) lives here
mount -t tmpfs -o mode=1777 tmpfs /tmp

fail() { echo "hil-init: $*"; sleep 1; poweroff -f; }  # no status line: the host says 125
for m in $(cat /erm/modules); do insmod "/lib/modules/$m.ko" || fail "insmod $m failed"; done
ip link add dev vcan0 type vcan && ip link set vcan0 up || fail "cannot bring vcan0 up"

export ERM_VCAN_IFACE=vcan0 ERM_BIN=/erm/bin ERM_OUT=/erm/out
mkdir -p /erm/out
cd /erm/repo || fail "no /erm/repo"
echo "ERM-HIL-START uptime=$(cut -d' ' -f1 /proc/uptime)"
{ /erm/guest_command </dev/null; echo $? >/tmp/status; } 2>&1 | tee /erm/out/guest.log
status=$(cat /tmp/status)

# /erm/out and the status go over ttyS1, which carries nothing else (no kernel messages);
# closing the port waits until it has sent everything.
{
  echo
  echo ERM-OUT-BEGIN
  tar -C /erm/out -cf - . | gzip | base64
  echo ERM-OUT-END
  echo "ERM-HIL-STATUS $status"
} >/dev/ttyS1
echo "ERM-HIL-STATUS $status"
sleep 1  # let the console drain too
poweroff -f
