#!/bin/sh
# Keep hp_wrist running: restarted a second after it exits, whatever the
# reason; the session log is appended to across restarts. It runs as the
# unprivileged user hpwrist (its devices are its group's: init, mdev.conf).
while true; do
    su -s /bin/sh hpwrist -c 'exec /usr/bin/hp_wrist --config /etc/handpose/hand.ini --record /var/log/session.hplog'
    echo "hp_wrist: exited with status $?, restarting in 1 s"
    sleep 1
done
