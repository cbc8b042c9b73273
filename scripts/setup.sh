#!/usr/bin/env bash
# Provisions what the workspace needs beyond Rust, from the repository root:
#   .deps/py           example-robot-data 6.0.0 (robot URDFs and meshes) and mujoco 3.17.0 (its
#                      wheel ships libmujoco), installed with pip --target;
#   .deps/mujoco/lib   libmujoco.so and libmujoco.so.3.17.0 symlinks to the wheel's library, the
#                      folder that .cargo/config.toml gives mujoco-rs as MUJOCO_DYNAMIC_LINK_DIR;
#   system packages    for `wbc-sim run --video` and its CI test (sim/tests/video.rs): EGL and
#                      Mesa (offscreen OpenGL, software rendering without a GPU), ffmpeg (H.264,
#                      WebP) and Chromium (the page's headless check); on Debian/Ubuntu, installed
#                      with apt-get when missing and run as root, else listed with the command.
#   .deps/npm          the Taplo CLI (npm @taplo/cli 0.7.0, taplo 0.9), which tests/schema.rs runs
#                      to check the task files against schema/wbc-task.schema.json (needs npm;
#                      WBC_NPM_DIR installs it elsewhere).
# Idempotent; prints nothing unless something fails or is missing.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

PY_DIR=.deps/py
MJ_VERSION=3.17.0
ERD_VERSION=6.0.0
LIB_DIR=.deps/mujoco/lib

python=${PYTHON:-python3}
command -v "$python" >/dev/null || python=python

missing=()
[[ -f $PY_DIR/example_robot_data-$ERD_VERSION.dist-info/METADATA &&
   -d $PY_DIR/cmeel.prefix/share/example-robot-data/robots ]] ||
    missing+=("example-robot-data==$ERD_VERSION")
[[ -f $PY_DIR/mujoco-$MJ_VERSION.dist-info/METADATA &&
   -f $PY_DIR/mujoco/libmujoco.so.$MJ_VERSION ]] ||
    missing+=("mujoco==$MJ_VERSION")

if ((${#missing[@]})); then
    mkdir -p "$PY_DIR"
    log=$(mktemp)
    # --upgrade replaces a partial earlier install of the same package instead of skipping it.
    if ! PIP_ROOT_USER_ACTION=ignore "$python" -m pip install --quiet --disable-pip-version-check \
        --no-warn-script-location --upgrade --target "$PY_DIR" --no-deps "${missing[@]}" \
        >"$log" 2>&1; then
        cat "$log" >&2
        rm -f "$log"
        echo "setup.sh: pip install ${missing[*]} failed" >&2
        exit 1
    fi
    rm -f "$log"
fi

# Relative links, so that the clone can move.
mkdir -p "$LIB_DIR"
target=../../py/mujoco/libmujoco.so.$MJ_VERSION
for name in libmujoco.so "libmujoco.so.$MJ_VERSION"; do
    if [[ $(readlink "$LIB_DIR/$name" 2>/dev/null) != "$target" ]]; then
        ln -sfn "$target" "$LIB_DIR/$name"
    fi
done
if [[ ! -f $LIB_DIR/libmujoco.so ]]; then
    echo "setup.sh: $LIB_DIR/libmujoco.so does not resolve to a file" >&2
    exit 1
fi

# System packages of --video (Debian/Ubuntu names).
video_packages=(libegl1 libegl-mesa0 libgl1-mesa-dri ffmpeg chromium)
if command -v dpkg-query >/dev/null; then
    absent=()
    for p in "${video_packages[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || absent+=("$p")
    done
    if ((${#absent[@]})); then
        if [[ $(id -u) == 0 ]] && command -v apt-get >/dev/null; then
            log=$(mktemp)
            if ! { apt-get update -qq &&
                DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
                    "${absent[@]}"; } >"$log" 2>&1; then
                cat "$log" >&2
                rm -f "$log"
                echo "setup.sh: apt-get install ${absent[*]} failed" >&2
                exit 1
            fi
            rm -f "$log"
        else
            echo "setup.sh: --video and its test need: sudo apt-get install ${absent[*]}" >&2
        fi
    fi
elif ! command -v ffmpeg >/dev/null; then
    echo "setup.sh: --video needs ffmpeg (libx264, libwebp), EGL + Mesa and Chromium" >&2
fi

# Taplo, only when missing (one npm install of a single package, no dependencies: ~10 s).
TAPLO_VERSION=0.7.0
NPM_DIR=${WBC_NPM_DIR:-.deps/npm}
taplo_pkg=$NPM_DIR/node_modules/@taplo/cli/package.json
if [[ ! -x $NPM_DIR/node_modules/.bin/taplo ]] ||
    ! grep -q "\"version\": \"$TAPLO_VERSION\"" "$taplo_pkg" 2>/dev/null; then
    if ! command -v npm >/dev/null; then
        echo "setup.sh: npm (Node.js) is needed to install the Taplo CLI (@taplo/cli)" >&2
        exit 1
    fi
    mkdir -p "$NPM_DIR"
    log=$(mktemp)
    if ! npm install --prefix "$NPM_DIR" --no-audit --no-fund --no-save --loglevel=error \
        "@taplo/cli@$TAPLO_VERSION" >"$log" 2>&1; then
        cat "$log" >&2
        rm -f "$log"
        echo "setup.sh: npm install @taplo/cli@$TAPLO_VERSION failed" >&2
        exit 1
    fi
    rm -f "$log"
fi
