# The containerized test rig: a gRPC router hashing on the world id, two gazecast-server
# replicas, the Node bridge with the viewer, and a client driving the columns scene.
#   docker compose -f docker/compose.yaml up --build
#   then open http://localhost:8080/?character=looks-ahead
# tests/clients/router.sh runs the same topology without containers, on loopback.
name: gazecast-rig

x-replica: &replica
  build: { context: .., dockerfile: docker/Dockerfile, target: server }
  # Worlds are created through the router; a replica starts with none.
  command: ["--no-world", "--admin-token", "${GAZECAST_ADMIN_TOKEN:-rig-admin}"]
  restart: unless-stopped

services:
  gazecast-1: *replica
  gazecast-2: *replica

  router:
    build: { context: .., dockerfile: docker/Dockerfile, target: router }
    environment:
      GAZECAST_REPLICAS: "gazecast-1:50051 gazecast-2:50051"
    depends_on:
      gazecast-1: { condition: service_healthy }
      gazecast-2: { condition: service_healthy }
    ports: ["50051:8080"]

  # Creates the world "columns-walk" through the router and walks two characters in it.
  driver:
    build: { context: .., dockerfile: docker/Dockerfile, target: driver }
    command: ["--server", "router:8080", "--world", "columns-walk",
              "--admin-token", "${GAZECAST_ADMIN_TOKEN:-rig-admin}", "--seconds", "86400"]
    depends_on: [router]
    restart: on-failure

  bridge:
    build: { context: .., dockerfile: docker/Dockerfile, target: bridge }
    command: ["--server", "router:8080", "--world", "columns-walk",
              "--token", "${GAZECAST_ADMIN_TOKEN:-rig-admin}"]
    depends_on: [router, driver]
    ports: ["8080:8080"]
