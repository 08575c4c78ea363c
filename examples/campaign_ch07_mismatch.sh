#!/usr/bin/env bash
# Chapter 7 arm in MuJoCo: nominal-model mass mismatch against control rate (6 points).
set -euo pipefail
. "$(dirname "$0")/find_cli.sh"
obs-mujoco campaign ch07.mujoco --vary mismatch=0.8:1.2:3 --vary control_hz=250,1000 --duration 4 --out runs/campaign-ch07-mismatch
