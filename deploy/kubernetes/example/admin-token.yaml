# A placeholder admin token (the token CreateWorld requires), for a trial only: the replicas
# read the Secret gazecast-admin, key `token`. Create your own instead of applying this:
#   kubectl create secret generic gazecast-admin --from-literal=token="$(openssl rand -hex 16)"
# It sits apart from the manifests so that `kubectl apply -f deploy/kubernetes/` never
# resets a token made that way.
apiVersion: v1
kind: Secret
metadata:
  name: gazecast-admin
  labels: { app.kubernetes.io/name: gazecast }
type: Opaque
stringData:
  token: "change-me"
