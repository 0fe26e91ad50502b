# gazecast images, built from one multi-stage recipe on Debian 12. The build stage runs the
# same scripts/setup.sh and CMake presets as CI, so CI exercises every step of it even
# though no Docker engine runs there. Targets:
#   server  gazecast-server (non-root, health-checked through grpc.health.v1)
#   router  nginx routing gRPC calls by world id (docker/router)
#   bridge  the Node WebSocket bridge serving the viewer
#   driver  the C++ columns_walk client, driving a scene through the router
# Build one with: docker build -f docker/Dockerfile --target server -t gazecast-server .

FROM debian:12 AS build
WORKDIR /src/gazecast
COPY . .
RUN bash scripts/setup.sh \
 && cmake --preset image && cmake --build --preset image

# The shared libraries the C++ programs need at run time, and nothing to build with.
FROM debian:12-slim AS runtime
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends libgrpc++1.51 libprotobuf32 libspdlog1.10 \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin gazecast

FROM runtime AS server
COPY --from=build /src/gazecast/build/server/app/gazecast-server /usr/local/bin/
COPY --from=build /src/gazecast/build/server/app/gazecast-health-probe /usr/local/bin/
USER gazecast
EXPOSE 50051 9100
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["gazecast-health-probe", "--address", "127.0.0.1:50051", "--timeout-ms", "2000"]
# Without arguments: the embedded columns world, its token printed on stdout.
ENTRYPOINT ["gazecast-server", "--listen", "0.0.0.0:50051", "--metrics-listen", "0.0.0.0:9100"]

FROM runtime AS driver
COPY --from=build /src/gazecast/build/client_examples/cpp/columns_walk /usr/local/bin/
USER gazecast
ENTRYPOINT ["columns_walk"]

FROM debian:12-slim AS router
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends nginx-light gettext-base \
 && rm -rf /var/lib/apt/lists/* \
 && mkdir -p /run/nginx /var/lib/nginx && chown -R www-data /run/nginx /var/lib/nginx /var/log/nginx
COPY docker/router/gazecast.conf.template /etc/gazecast/gazecast.conf.template
COPY docker/router/entrypoint.sh /usr/local/bin/gazecast-router
USER www-data
EXPOSE 8080
ENTRYPOINT ["gazecast-router"]

FROM debian:12-slim AS bridge
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends nodejs \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin gazecast
WORKDIR /opt/gazecast
COPY --from=build /src/gazecast/proto proto
COPY --from=build /src/gazecast/client_examples/node client_examples/node
COPY --from=build /src/gazecast/client_examples/viewer client_examples/viewer
USER gazecast
EXPOSE 8080
ENTRYPOINT ["node", "client_examples/node/bridge.js", "--listen", "0.0.0.0:8080"]
