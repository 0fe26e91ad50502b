# The containerized rig: a gRPC router hashing on the world id, two gazecast-server
# replicas that checkpoint their worlds to a volume each, a client driving the columns
# scene through the router, and the relay tier: two Node bridges with the viewer behind
# nginx (the browsers spread over them, the server paying one watcher per bridge).
#   bash scripts/build_images.sh
#   podman-compose -f docker/compose.yaml up -d    (or: docker compose -f docker/compose.yaml up -d)
#   then open http://localhost:8080/?character=looks-ahead
# Build with build_images.sh rather than `up --build`: podman-compose would build without
# the docker format (so without HEALTHCHECK) and without the npm CA-bundle secret.
# Host ports: GAZECAST_ROUTER_PORT (50051) and GAZECAST_VIEWER_PORT (8080), on
# GAZECAST_BIND (127.0.0.1; 0.0.0.0 opens them to the network, with GAZECAST_ADMIN_TOKEN
# set to a secret of yours); each replica's own port for an operator's direct look,
# GAZECAST_REPLICA_1_PORT (50061) and GAZECAST_REPLICA_2_PORT (50062), on 127.0.0.1 only.
# tests/containers/rig.sh runs and checks this file; tests/clients/router.sh runs the same
# topology without containers, on loopback.
name: gazecast-rig

x-replica: &replica
  image: gazecast-server:${GAZECAST_IMAGE_TAG:-latest}
  build: { context: .., dockerfile: docker/Dockerfile, target: server }
  # Worlds are created through the router; a replica starts with none, then with those its
  # checkpoint volume holds (each world written every second and at SIGTERM).
  command: ["--no-world", "--admin-token", "${GAZECAST_ADMIN_TOKEN:-rig-admin}",
            "--checkpoint-dir", "/var/lib/gazecast/checkpoints"]
  # Health: the image's HEALTHCHECK (grpc.health.v1), which depends_on below waits for.
  restart: unless-stopped
  # SIGTERM checkpoints every world before the server exits.
  stop_grace_period: 30s

x-bridge: &bridge
  image: gazecast-bridge:${GAZECAST_IMAGE_TAG:-latest}
  build: { context: .., dockerfile: docker/Dockerfile, target: bridge }
  depends_on: [router, driver]
  # Healthy (the image's HEALTHCHECK, GET /readyz) once it watches the world.
  restart: unless-stopped

services:
  gazecast-1:
    <<: *replica
    volumes: ["checkpoints-1:/var/lib/gazecast"]
    ports: ["127.0.0.1:${GAZECAST_REPLICA_1_PORT:-50061}:50051"]
  gazecast-2:
    <<: *replica
    volumes: ["checkpoints-2:/var/lib/gazecast"]
    ports: ["127.0.0.1:${GAZECAST_REPLICA_2_PORT:-50062}:50051"]

  router:
    image: gazecast-router:${GAZECAST_IMAGE_TAG:-latest}
    build: { context: .., dockerfile: docker/Dockerfile, target: router }
    environment:
      GAZECAST_REPLICAS: "gazecast-1:50051 gazecast-2:50051"
    depends_on:
      gazecast-1: { condition: service_healthy }
      gazecast-2: { condition: service_healthy }
    ports: ["${GAZECAST_BIND:-127.0.0.1}:${GAZECAST_ROUTER_PORT:-50051}:8080"]
    restart: unless-stopped

  # Creates the world "columns-walk" through the router and walks two characters in it.
  driver:
    image: gazecast-driver:${GAZECAST_IMAGE_TAG:-latest}
    build: { context: .., dockerfile: docker/Dockerfile, target: driver }
    command: ["--server", "router:8080", "--world", "columns-walk",
              "--admin-token", "${GAZECAST_ADMIN_TOKEN:-rig-admin}", "--seconds", "86400"]
    depends_on: [router]
    restart: on-failure

  # The relay tier: two bridges of the world, each one watcher of it, and nginx spreading
  # the browsers over them (least connections; the router image, as a WebSocket relay).
  bridge-1:
    <<: *bridge
    command: ["--server", "router:8080", "--world", "columns-walk",
              "--token", "${GAZECAST_ADMIN_TOKEN:-rig-admin}", "--name", "bridge-1"]
  bridge-2:
    <<: *bridge
    command: ["--server", "router:8080", "--world", "columns-walk",
              "--token", "${GAZECAST_ADMIN_TOKEN:-rig-admin}", "--name", "bridge-2"]

  relay:
    image: gazecast-router:${GAZECAST_IMAGE_TAG:-latest}
    build: { context: .., dockerfile: docker/Dockerfile, target: router }
    environment:
      GAZECAST_ROUTER_KIND: relay
      GAZECAST_BRIDGES: "bridge-1:8080 bridge-2:8080"
    depends_on:
      bridge-1: { condition: service_healthy }
      bridge-2: { condition: service_healthy }
    ports: ["${GAZECAST_BIND:-127.0.0.1}:${GAZECAST_VIEWER_PORT:-8080}:8080"]
    restart: unless-stopped

volumes:
  checkpoints-1:
  checkpoints-2:
