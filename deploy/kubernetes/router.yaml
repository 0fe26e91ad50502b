# The router: nginx hashing each call's x-gazecast-world onto the replicas' stable names
# (docker/router). Stateless, so a Deployment of two; clients reach it as gazecast-router.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gazecast-router
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: router }
spec:
  replicas: 2
  selector:
    matchLabels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: router }
  template:
    metadata:
      labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: router }
    spec:
      # www-data, as in the image.
      securityContext:
        runAsNonRoot: true
        runAsUser: 33
        runAsGroup: 33
        seccompProfile: { type: RuntimeDefault }
      containers:
        - name: router
          image: gazecast-router:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: GAZECAST_REPLICAS
              valueFrom: { configMapKeyRef: { name: gazecast-config, key: GAZECAST_REPLICAS } }
          ports:
            - { name: grpc, containerPort: 8080 }
          securityContext:
            allowPrivilegeEscalation: false
            capabilities: { drop: ["ALL"] }
          # nginx accepts connections on its gRPC port: the image's health check (an exec
          # probe rather than tcpSocket, which podman plays as `nc`, not in the image).
          # nginx starts once every replica's name resolves: startupProbe waits for that.
          startupProbe:
            exec: { command: ["gazecast-router-health"] }
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            exec: { command: ["gazecast-router-health"] }
            periodSeconds: 5
          livenessProbe:
            exec: { command: ["gazecast-router-health"] }
            periodSeconds: 10
          resources:
            requests: { cpu: 100m, memory: 64Mi }
            limits: { memory: 256Mi }
---
apiVersion: v1
kind: Service
metadata:
  name: gazecast-router
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: router }
spec:
  selector: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: router }
  ports:
    - { name: grpc, port: 50051, targetPort: grpc }
