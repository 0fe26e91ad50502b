# gazecast server image. It runs the same setup and build scripts as CI, so CI exercises
# every step of this recipe (no Docker engine is needed to keep it honest).
FROM debian:12
WORKDIR /src/gazecast
COPY . .
RUN bash scripts/setup.sh && bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGAZECAST_BUILD_TESTS=OFF
EXPOSE 50051 9100
# The start-up world is the embedded columns scene; its token is printed on stdout.
ENTRYPOINT ["./build/server/app/gazecast-server", "--listen", "0.0.0.0:50051", "--metrics-listen", "0.0.0.0:9100"]
