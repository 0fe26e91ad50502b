# The gazecast-server replicas: a StatefulSet, so each has a stable name (gazecast-0,
# gazecast-1, ...) that the router hashes worlds onto, and its own volume of checkpoints, so
# a replica that restarts (on any node) comes back with its worlds.
apiVersion: v1
kind: Service
metadata:
  name: gazecast
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: replica }
spec:
  # Headless: gives each pod the DNS name gazecast-N.gazecast. Not-ready pods keep their
  # names, so the router (which starts once every name resolves) does not wait for them.
  clusterIP: None
  publishNotReadyAddresses: true
  selector: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: replica }
  ports:
    - { name: grpc, port: 50051, targetPort: grpc }
    - { name: metrics, port: 9100, targetPort: metrics }
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: gazecast
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: replica }
spec:
  serviceName: gazecast
  replicas: 2
  # Replicas hold different worlds; none waits for another to start.
  podManagementPolicy: Parallel
  selector:
    matchLabels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: replica }
  template:
    metadata:
      labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: replica }
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001  # the checkpoint volume is writable by the server
        seccompProfile: { type: RuntimeDefault }
      # SIGTERM checkpoints every world before the server exits.
      terminationGracePeriodSeconds: 30
      containers:
        - name: gazecast-server
          image: gazecast-server:latest
          imagePullPolicy: IfNotPresent
          # After the image's entrypoint (gazecast-server --listen 0.0.0.0:50051
          # --metrics-listen 0.0.0.0:9100).
          args: ["--no-world", "--admin-token", "$(GAZECAST_ADMIN_TOKEN)",
                 "--checkpoint-dir", "/var/lib/gazecast/checkpoints",
                 "--checkpoint-interval-s", "$(GAZECAST_CHECKPOINT_INTERVAL_S)",
                 "--log-level", "$(GAZECAST_LOG_LEVEL)"]
          envFrom:
            - configMapRef: { name: gazecast-config }
          env:
            - name: GAZECAST_ADMIN_TOKEN
              valueFrom: { secretKeyRef: { name: gazecast-admin, key: token } }
          ports:
            - { name: grpc, containerPort: 50051 }
            - { name: metrics, containerPort: 9100 }
          securityContext:
            allowPrivilegeEscalation: false
            capabilities: { drop: ["ALL"] }
          # grpc.health.v1 through the image's probe (Kubernetes 1.27+ can use its own
          # `grpc: { port: 50051 }` probe instead). The server answers once its checkpoints
          # are restored; startupProbe gives that up to two minutes.
          startupProbe:
            exec: { command: ["gazecast-health-probe", "--address", "127.0.0.1:50051", "--timeout-ms", "2000"] }
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            exec: { command: ["gazecast-health-probe", "--address", "127.0.0.1:50051", "--timeout-ms", "2000"] }
            periodSeconds: 5
            timeoutSeconds: 3
          livenessProbe:
            exec: { command: ["gazecast-health-probe", "--address", "127.0.0.1:50051", "--timeout-ms", "2000"] }
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          resources:
            requests: { cpu: 500m, memory: 256Mi }
            limits: { memory: 2Gi }
          volumeMounts:
            - { name: checkpoints, mountPath: /var/lib/gazecast }
  volumeClaimTemplates:
    - metadata:
        name: checkpoints
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: { storage: 1Gi }
