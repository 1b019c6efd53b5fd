#!/bin/bash
# Build the image and run its default command (the Table 1 demo), then check the output.
# Uses docker when a Docker engine answers, else podman (with a locally made base image,
# since there may be no Docker Hub; see shared/notes/environment.md).
#   bash scripts/container.sh [bookworm|trixie] [--tests | --build-only | --run-only]
# (bookworm: dolfinx 0.5.2, the default; trixie: 0.9.0). --tests also runs the README's
# test command inside the image, serial and on 2 ranks (--run-only: the same without the
# tests marked heavy); --build-only stops after the
# build, --run-only uses an image built before. The demo's figure and table are kept in
# results/container-DEBIAN/.
# Exit status: 0 passed, 3 the demo's check or a test failed inside the image, other
# values: the image could not be built or run on this machine.
set -euo pipefail
cd "$(dirname "$0")/.."
DEBIAN=${1:-bookworm}
MODE=${2:-}
IMAGE=fenics-membrane:$DEBIAN
OUT=$PWD/results/container-$DEBIAN

if command -v docker >/dev/null && docker info >/dev/null 2>&1; then
    ENGINE=docker
else
    ENGINE=podman
    if ! command -v podman >/dev/null || ! command -v debootstrap >/dev/null; then
        apt-get update -qq
        apt-get install -y -qq podman runc debootstrap >/dev/null
    fi
    # This sandbox has no CAP_SYS_RESOURCE and hybrid cgroups.
    export CONTAINERS_CONF=${CONTAINERS_CONF:-$PWD/scripts/containers.conf}
fi

if [ "$MODE" != --run-only ]; then
    if [ "$ENGINE" = podman ] && ! podman image exists localhost/debian:$DEBIAN; then
        echo "container: making the base image debian:$DEBIAN with debootstrap"
        MIRROR=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null \
                 || true)
        ROOTFS=$(mktemp -d)
        debootstrap --variant=minbase "$DEBIAN" "$ROOTFS" "${MIRROR:-http://deb.debian.org/debian}" \
            >/dev/null
        tar -C "$ROOTFS" -c . | podman import - localhost/debian:$DEBIAN >/dev/null
        rm -rf "$ROOTFS"
    fi
    echo "container: building $IMAGE with $ENGINE"
    $ENGINE build -q --build-arg DEBIAN="$DEBIAN" -t "$IMAGE" . >/dev/null
    [ "$MODE" = --build-only ] && { echo "container: built $IMAGE"; exit 0; }
fi

mkdir -p "$OUT"
echo "container: running the default command (output kept in $OUT)"
$ENGINE run --rm -v "$OUT:/results" "$IMAGE" | tee "$OUT/stdout.txt"
grep -q "^oblate *0.750 *5.5495" "$OUT/stdout.txt" \
    || { echo "container: the demo's table is wrong in $IMAGE" >&2; exit 3; }
test -s "$OUT/table1_profiles.png" \
    || { echo "container: the demo wrote no figure in $IMAGE" >&2; exit 3; }
echo "container: OK (Table 1 reproduced, figure written to $OUT)"
if [ "$MODE" = --tests ] || [ "$MODE" = --run-only ]; then
    # --run-only (CI's, after the host ran everything): the serial and MPI passes leave out the tests
    # marked heavy (demos, diagrams, long branches) to fit CI's budget; --tests runs all.
    SELECT="not mpi"
    SELECT_MPI="mpi"
    if [ "$MODE" = --run-only ]; then
        SELECT="not mpi and not heavy"
        SELECT_MPI="mpi and not heavy"
        echo "container: the serial and MPI passes leave out the tests marked heavy (they ran on the host)"
    fi
    echo "container: running the test suite in $IMAGE"
    $ENGINE run --rm -e SELECT="$SELECT" -e SELECT_MPI="$SELECT_MPI" "$IMAGE" bash -c 'python3 -c "import dolfinx; print(\"dolfinx\", dolfinx.__version__)" \
        && python3 -m pytest -q -n 2 -m "$SELECT" tests \
        && mpirun -n 2 --allow-run-as-root --oversubscribe python3 -m pytest -q -p no:cacheprovider -m "$SELECT_MPI" tests' \
        || { echo "container: TESTS FAILED in $IMAGE" >&2; exit 3; }
    echo "container: tests passed in $IMAGE"
fi
