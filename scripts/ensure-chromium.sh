#!/usr/bin/env bash
# The explorer's end-to-end test drives Debian's Chromium; install it when missing (root only).
set -euo pipefail
if command -v chromium >/dev/null && command -v chromedriver >/dev/null; then exit 0; fi
if [ "$(id -u)" != 0 ]; then
  echo "ensure-chromium: install Debian packages chromium and chromium-driver (needs root)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq chromium chromium-driver >/dev/null
