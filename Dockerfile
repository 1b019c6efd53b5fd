# fenics-membrane on Debian's FEniCSx (dolfinx 0.5.2 on bookworm; trixie works the same).
#   docker build -t fenics-membrane .                       (--build-arg DEBIAN=trixie for 0.9.0)
#   docker run --rm -v "$PWD/results:/results" fenics-membrane
# The default command reproduces Table 1 and writes its figure to /results.
ARG DEBIAN=bookworm
FROM debian:${DEBIAN}

# Without recommended packages (sphinx, docs, ...): about a fifth of the download. The C
# compiler is named because FFCx compiles the forms at run time.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        python3-dolfinx python3-slepc4py python3-matplotlib python3-scipy python3-pytest python3-pytest-xdist \
        python3-meshio evolver-nox \
        python3-pip python3-setuptools python3-venv openmpi-bin gcc libc6-dev \
 && rm -rf /var/lib/apt/lists/*

ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
WORKDIR /opt/fenics-membrane
COPY . .
RUN python3 -m pip install --root-user-action=ignore --no-deps --no-build-isolation \
        --break-system-packages . \
 && cd / && fenics-membrane warm --quiet

VOLUME /results
CMD ["python3", "demos/demo_table1.py", "--out", "/results"]
