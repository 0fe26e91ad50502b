# The relay tier: bridges (client_examples/node/bridge.js) each watching the world
# GAZECAST_BRIDGE_WORLD through the router, one gRPC watcher apiece, and nginx spreading the
# browsers' WebSockets over the ready ones (docker/router/relay.conf.template). A world
# watched by more browsers than one bridge can feed gets more bridge replicas; the server
# pays one watcher per bridge. Browsers reach the viewer and /ws as gazecast-relay:80.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gazecast-bridge
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: bridge }
spec:
  replicas: 2
  selector:
    matchLabels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: bridge }
  template:
    metadata:
      labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: bridge }
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: { type: RuntimeDefault }
      containers:
        - name: bridge
          image: gazecast-bridge:latest
          imagePullPolicy: IfNotPresent
          args: ["--server", "gazecast-router:50051", "--world", "$(GAZECAST_BRIDGE_WORLD)",
                 "--token", "$(GAZECAST_ADMIN_TOKEN)"]
          envFrom:
            - configMapRef: { name: gazecast-config }
          env:
            - name: GAZECAST_ADMIN_TOKEN
              valueFrom: { secretKeyRef: { name: gazecast-admin, key: token } }
          ports:
            - { name: http, containerPort: 8080 }
          securityContext:
            allowPrivilegeEscalation: false
            capabilities: { drop: ["ALL"] }
          # Ready once it watches the world and has its state (503 before): only then does
          # the gazecast-bridges Service send it browsers. Alive while it serves at all.
          readinessProbe:
            httpGet: { path: /readyz, port: http }
            periodSeconds: 2
          livenessProbe:
            httpGet: { path: /healthz, port: http }
            periodSeconds: 10
          resources:
            requests: { cpu: 250m, memory: 128Mi }
            limits: { memory: 512Mi }
---
# The ready bridges, one address (kube-proxy spreads connections over the ready pods).
apiVersion: v1
kind: Service
metadata:
  name: gazecast-bridges
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: bridge }
spec:
  selector: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: bridge }
  ports:
    - { name: http, port: 8080, targetPort: http }
---
# nginx as the WebSocket relay in front of the bridges: the router image, relay kind.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gazecast-relay
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: relay }
spec:
  replicas: 2
  selector:
    matchLabels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: relay }
  template:
    metadata:
      labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: relay }
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 33
        runAsGroup: 33
        seccompProfile: { type: RuntimeDefault }
      containers:
        - name: relay
          image: gazecast-router:latest
          imagePullPolicy: IfNotPresent
          env:
            - { name: GAZECAST_ROUTER_KIND, value: relay }
            - name: GAZECAST_BRIDGES
              valueFrom: { configMapKeyRef: { name: gazecast-config, key: GAZECAST_BRIDGES } }
          ports:
            - { name: http, containerPort: 8080 }
          securityContext:
            allowPrivilegeEscalation: false
            capabilities: { drop: ["ALL"] }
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
  name: gazecast-relay
  labels: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: relay }
spec:
  selector: { app.kubernetes.io/name: gazecast, app.kubernetes.io/component: relay }
  ports:
    - { name: http, port: 80, targetPort: http }
