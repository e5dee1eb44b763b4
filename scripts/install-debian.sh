#!/usr/bin/env bash
# The Debian packages bwibots uses: Festival (text2wave) with a 16 kHz voice and espeak-ng for
# speech, sox to convert audio, and ROS 1 (rospy, the master, actionlib and the message packages
# the ROS backend speaks: hal/ros), Chromium, the browser the view's tests drive through Playwright
# (app/view), and Mosquitto, the MQTT broker of the fleet (app/fleet). Installs what is missing; does nothing when all is there.
# Needs root (or sudo) and Debian's package archive; says so and goes on without them otherwise,
# so the tests that need speech, ROS or a browser skip with that reason.
set -u
packages=(festival festvox-kallpc16k espeak-ng sox
          python3-rospy python3-rosmaster python3-actionlib python3-std-msgs python3-geometry-msgs
          python3-nav-msgs python3-sensor-msgs python3-actionlib-msgs python3-move-base-msgs python3-tf2-msgs
          python3-tf2-ros python3-rosbag python3-rosgraph-msgs
          chromium mosquitto)
missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if ! command -v apt-get >/dev/null 2>&1; then
  echo "install-debian.sh: no apt-get here; speech, ROS, the browser and the broker need: ${missing[*]}" >&2
  exit 0
fi
sudo=""
[ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null 2>&1 && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
if ! { $sudo apt-get update -qq && $sudo apt-get install -y -qq "${missing[@]}"; } >/dev/null 2>&1; then
  echo "install-debian.sh: could not install ${missing[*]}; speech, ROS, browser and fleet tests will skip" >&2
fi
exit 0
