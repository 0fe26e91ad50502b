# gazecast build-and-test image. It runs the same setup script as CI, so CI exercises every
# step of this recipe (no Docker engine is needed to keep it honest).
FROM debian:12
WORKDIR /src/gazecast
COPY . .
RUN bash scripts/setup.sh && bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo
# The offline simulator on the paper's columns scene; the gRPC server arrives with the service.
CMD ["./build/server/sim/gazecast-sim", "scenes/columns.json", "--summary"]
