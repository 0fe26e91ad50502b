# The admin token CreateWorld requires. Replace it before deploying:
#   kubectl create secret generic gazecast-admin --from-literal=token="$(openssl rand -hex 16)"
apiVersion: v1
kind: Secret
metadata:
  name: gazecast-admin
  labels: { app.kubernetes.io/name: gazecast }
type: Opaque
stringData:
  token: "change-me"
