# gazecast images, built from one multi-stage recipe on Debian 12. Targets:
#   server  gazecast-server (non-root, health-checked through grpc.health.v1)
#   router  nginx routing gRPC calls by world id, or (GAZECAST_ROUTER_KIND=relay) browsers over bridges (docker/router)
#   bridge  the Node WebSocket bridge serving the viewer
#   driver  the C++ columns_walk client, driving a scene through the router
# Build them all with `bash scripts/build_images.sh`, or one with (the secret is the
# machine's extra CA bundle for npm, where it has one; HEALTHCHECK needs podman's docker
# format):
#   podman build --network host --format docker --secret id=ca,src="$NODE_EXTRA_CA_CERTS" \
#     -f docker/Dockerfile --target server -t gazecast-server .
#   docker build -f docker/Dockerfile --target server -t gazecast-server .

# ---- build stages: never shipped -----------------------------------------------------------

# The C++ programs, with only the packages their build needs. The package list comes first
# and alone, so a source change rebuilds from the cached packages.
FROM debian:12 AS build
WORKDIR /src/gazecast
COPY scripts/setup.sh scripts/setup.sh
RUN bash scripts/setup.sh --build-only && rm -rf /var/lib/apt/lists/*
COPY CMakeLists.txt CMakePresets.json ./
COPY cmake cmake
COPY scripts/*.cmake scripts/
COPY scenes scenes
COPY proto proto
COPY server server
COPY client_examples/cpp client_examples/cpp
# Only what the images ship, stripped of their debug information.
RUN cmake --preset image \
 && cmake --build --preset image --target gazecast-server gazecast-health-probe columns_walk \
 && mkdir /out \
 && cp build/server/app/gazecast-server build/server/app/gazecast-health-probe \
       build/client_examples/cpp/columns_walk /out/ \
 && strip --strip-unneeded /out/*

# The JavaScript clients' run-time packages, exactly as their lock files say. npm needs the
# machine's extra CA bundle where TLS is intercepted: pass it as the build secret `ca`
# (without it, this is a plain `npm ci`).
FROM debian:12-slim AS node-packages
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends nodejs npm ca-certificates \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/gazecast
# Both depend on gazecast-client (file:../js). Debian's npm 9 installs a folder dependency as
# a copy of the package (install-links), not a link: the package must be whole here.
COPY client_examples/js/package.json client_examples/js/
COPY client_examples/js/src client_examples/js/src
COPY client_examples/node/package.json client_examples/node/package-lock.json client_examples/node/
COPY client_examples/viewer/package.json client_examples/viewer/package-lock.json client_examples/viewer/
RUN --mount=type=secret,id=ca,required=false \
    if [ -s /run/secrets/ca ]; then export NODE_EXTRA_CA_CERTS=/run/secrets/ca; fi \
 && for dir in client_examples/node client_examples/viewer; do \
      (cd $dir && npm ci --omit=dev --no-audit --no-fund --loglevel=error) || exit 1; \
    done

# ---- run-time images -----------------------------------------------------------------------

# The user the images run as (10001; the Kubernetes manifests name it).
FROM debian:12-slim AS user
RUN groupadd --system --gid 10001 gazecast \
 && useradd --system --uid 10001 --gid gazecast --home-dir /nonexistent --shell /usr/sbin/nologin gazecast

# The shared libraries the C++ programs need at run time, and nothing to build with.
FROM user AS runtime
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends libgrpc++1.51 libprotobuf32 libspdlog1.10 \
 && apt-get clean && rm -rf /var/lib/apt/lists/*

FROM runtime AS server
COPY --from=build /out/gazecast-server /out/gazecast-health-probe /usr/local/bin/
# Checkpoints go here (--checkpoint-dir): mount a volume on it to keep worlds over restarts.
RUN mkdir -p /var/lib/gazecast && chown gazecast /var/lib/gazecast
USER gazecast
EXPOSE 50051 9100
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["gazecast-health-probe", "--address", "127.0.0.1:50051", "--timeout-ms", "2000"]
# Without arguments: the embedded columns world, its token printed on stdout.
ENTRYPOINT ["gazecast-server", "--listen", "0.0.0.0:50051", "--metrics-listen", "0.0.0.0:9100"]

FROM runtime AS driver
COPY --from=build /out/columns_walk /usr/local/bin/
USER gazecast
ENTRYPOINT ["columns_walk"]

FROM debian:12-slim AS router
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends nginx-light gettext-base \
 && apt-get clean && rm -rf /var/lib/apt/lists/* \
 && mkdir -p /run/nginx /var/lib/nginx && chown -R www-data /run/nginx /var/lib/nginx /var/log/nginx
COPY docker/router/gazecast.conf.template docker/router/relay.conf.template /etc/gazecast/
COPY docker/router/entrypoint.sh /usr/local/bin/gazecast-router
COPY docker/router/health.sh /usr/local/bin/gazecast-router-health
USER www-data
EXPOSE 8080
# Healthy while nginx accepts connections on its gRPC port (the replicas have their own).
HEALTHCHECK --interval=10s --timeout=3s --start-period=2s --retries=3 CMD ["gazecast-router-health"]
ENTRYPOINT ["gazecast-router"]

FROM user AS bridge
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends nodejs \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/gazecast
COPY proto proto
# gazecast-client, where the links in the node_modules below point (../../js).
COPY client_examples/js/package.json client_examples/js/
COPY client_examples/js/src client_examples/js/src
COPY client_examples/node/*.js client_examples/node/package.json client_examples/node/
COPY client_examples/viewer/*.js client_examples/viewer/*.html client_examples/viewer/*.css \
     client_examples/viewer/package.json client_examples/viewer/
# The viewer's default avatar (issue 28), drawn for every character.
COPY client_examples/viewer/avatars/sample.vrm client_examples/viewer/avatars/
COPY --from=node-packages /opt/gazecast/client_examples/node/node_modules client_examples/node/node_modules
COPY --from=node-packages /opt/gazecast/client_examples/viewer/node_modules client_examples/viewer/node_modules
USER gazecast
EXPOSE 8080
# Healthy once it watches its world and has its state (GET /readyz): a relay sends browsers
# only to such bridges. (/healthz answers whenever it serves: Kubernetes' liveness.)
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["node", "-e", "fetch('http://127.0.0.1:8080/readyz').then((r) => process.exit(r.ok ? 0 : 1), () => process.exit(1))"]
ENTRYPOINT ["node", "client_examples/node/bridge.js", "--listen", "0.0.0.0:8080"]
