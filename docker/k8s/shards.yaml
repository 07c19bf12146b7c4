# Ella Memory shards on Kubernetes: a StatefulSet of ella-memory-server pods, each with its own
# volume, behind a headless Service that gives every pod a stable name
# (ella-shard-0.ella-shards, ella-shard-1.ella-shards, ...). envoy.yaml routes each call to one
# of them by a consistent hash of its x-ella-agent header (README, "Sharding by agent").
#
# Every shard holds the same token signing key, so a token works on every shard:
#   openssl rand -base64 32 > token.key
#   kubectl create secret generic ella-token-key --from-file=token.key
#   kubectl apply -f shards.yaml -f envoy.yaml
# The image is the one docker/Dockerfile builds; push it where the cluster pulls from and set
# `image:` below.
apiVersion: v1
kind: Service
metadata:
  name: ella-shards
  labels: {app: ella-shard}
spec:
  clusterIP: None          # headless: one DNS name per pod, no load balancing here
  publishNotReadyAddresses: true
  selector: {app: ella-shard}
  ports:
    - {name: grpc, port: 50051, targetPort: 50051}
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: ella-shard
spec:
  serviceName: ella-shards
  replicas: 3              # adding shards: README, "Adding a shard"
  podManagementPolicy: Parallel
  selector:
    matchLabels: {app: ella-shard}
  template:
    metadata:
      labels: {app: ella-shard}
    spec:
      terminationGracePeriodSeconds: 30   # the server drains calls for up to 5 s on SIGTERM
      securityContext:
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001                    # the volume is writable by the image's user ella
      containers:
        - name: ella-memory-server
          image: ella-memory:latest
          args: ["--listen", "0.0.0.0:50051", "--data_dir", "/var/lib/ella/data", "--auth",
                 "--admin_token_file", "/var/lib/ella/admin-token",
                 "--token_signing_key_file", "/etc/ella/token.key"]
          ports:
            - {name: grpc, containerPort: 50051}
          # grpc.health.v1 needs no token (Kubernetes 1.24 and later probe gRPC natively).
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
          livenessProbe:
            grpc: {port: 50051}
            initialDelaySeconds: 120      # a large shard rebuilds its indexes at start
            periodSeconds: 10
          resources:
            requests: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: data, mountPath: /var/lib/ella}
            - {name: token-key, mountPath: /etc/ella, readOnly: true}
      volumes:
        - name: token-key
          secret:
            secretName: ella-token-key
            defaultMode: 0400
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 20Gi}
