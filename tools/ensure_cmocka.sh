#!/bin/sh
# Make sure CMocka's headers and library are there; install libcmocka-dev when
# missing and running as root, otherwise say what to install.
if pkg-config --exists cmocka 2>/dev/null || [ -f /usr/include/cmocka.h ]; then
    exit 0
fi
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "CMocka missing: installing libcmocka-dev"
    (apt-get install -y -qq libcmocka-dev >/dev/null 2>&1 ||
        { apt-get update -qq >/dev/null 2>&1 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libcmocka-dev >/dev/null; }) && exit 0
    echo "error: could not install libcmocka-dev" >&2
    exit 1
fi
echo "error: CMocka is missing; install it (Debian: sudo apt-get install libcmocka-dev)" >&2
exit 1
