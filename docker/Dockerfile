# ella-memory-server and its tools in a Debian 12 image: a build stage with the project's own
# dependency script and CMake build, and a runtime stage with only the binaries and the shared
# libraries they load. Build from the repository root:
#   docker build -f docker/Dockerfile -t ella-memory .   (docker/make-base-image.sh first where
#   no registry is reachable; --network host where the daemon has no bridge)
ARG BASE=debian:12

FROM ${BASE} AS build
WORKDIR /src
COPY scripts/setup-deps.sh scripts/setup-deps.sh
RUN bash scripts/setup-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -DCMAKE_UNITY_BUILD=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g0 -DNDEBUG" -DELLA_BUILD_TESTS=OFF \
      > /build-configure.log \
 && cmake --build /build -j "$(nproc)" \
      --target ella-memory-server ellactl ella-sim ella-agent ella-community
RUN mkdir -p /out/bin \
 && cp /build/server/ella-memory-server /build/tools/ellactl /build/tools/sim/ella-sim \
      /build/tools/ella-agent /build/tools/ella-community /out/bin/ \
 && strip /out/bin/* \
 && bash docker/runtime-packages.sh /out/bin/* > /out/runtime-packages

FROM ${BASE}
COPY --from=build /out/runtime-packages /tmp/runtime-packages
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      $(cat /tmp/runtime-packages) \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages \
 && useradd --system --uid 10001 --home-dir /var/lib/ella --create-home ella
# Set here because a base made by `docker import` (make-base-image.sh) carries no environment.
ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
COPY --from=build /out/bin/ /usr/local/bin/
USER ella
WORKDIR /var/lib/ella
VOLUME /var/lib/ella
EXPOSE 50051
# grpc.health.v1 needs no token; NOT_SERVING while the server drains on SIGTERM. A server given
# another --listen sets ELLA_HEALTH_SERVER to match.
ENV ELLA_HEALTH_SERVER=127.0.0.1:50051
HEALTHCHECK --interval=5s --timeout=5s --start-period=120s \
  CMD ellactl --server "$ELLA_HEALTH_SERVER" --timeout 3 health
ENTRYPOINT ["ella-memory-server"]
# Off loopback the server requires --auth: the first start writes the admin token's secret
# into the volume (docker exec ... cat /var/lib/ella/admin-token).
CMD ["--listen", "0.0.0.0:50051", "--data_dir", "/var/lib/ella/data", "--auth", \
     "--admin_token_file", "/var/lib/ella/admin-token"]
