# Settings shared by the replicas, the router and the relay tier. The admin token is the Secret
# gazecast-admin (example/admin-token.yaml says how to make it).
apiVersion: v1
kind: ConfigMap
metadata:
  name: gazecast-config
  labels: { app.kubernetes.io/name: gazecast }
data:
  # The router hashes each call's x-gazecast-world over these, the StatefulSet's stable
  # addresses (pod.headless-service). Scaling the StatefulSet means listing its pods here and
  # restarting the router: worlds then move only from or to the replicas added or removed.
  GAZECAST_REPLICAS: "gazecast-0.gazecast:50051 gazecast-1.gazecast:50051"
  GAZECAST_CHECKPOINT_INTERVAL_S: "1"
  # The relay tier (relay.yaml): the world the bridges watch, and the relay's upstream (the
  # Service of the ready bridges).
  GAZECAST_BRIDGE_WORLD: "columns-walk"
  GAZECAST_BRIDGES: "gazecast-bridges:8080"
  GAZECAST_LOG_LEVEL: "info"
