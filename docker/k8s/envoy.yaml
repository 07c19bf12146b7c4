# Envoy in front of the shards of shards.yaml: a ring hash on the x-ella-agent header, the
# equivalent of docker/nginx/ella-shards.conf. Clients connect to the Service "ella" on port
# 50051; calls that span agents go to each shard's own name instead (ellactl --shards
# ella-shard-0.ella-shards:50051,...).
#
# Each shard is an endpoint of its own stable DNS name, and the ring hashes those names
# (use_hostname_for_hashing), not pod IPs: a restarted pod keeps its agents. No retries and no
# outlier detection: an agent's calls go to its shard or fail with UNAVAILABLE. Adding a shard
# means adding its endpoint here (README, "Adding a shard"). The names are in the namespace
# "default": change ".default." for another.
apiVersion: v1
kind: ConfigMap
metadata:
  name: ella-envoy
data:
  envoy.yaml: |
    static_resources:
      listeners:
        - name: grpc
          address:
            socket_address: {address: 0.0.0.0, port_value: 50051}
          filter_chains:
            - filters:
                - name: envoy.filters.network.http_connection_manager
                  typed_config:
                    "@type": type.googleapis.com/envoy.extensions.filters.network.http_connection_manager.v3.HttpConnectionManager
                    stat_prefix: ella
                    codec_type: HTTP2
                    stream_idle_timeout: 600s
                    route_config:
                      virtual_hosts:
                        - name: ella
                          domains: ["*"]
                          routes:
                            - match: {prefix: "/"}
                              route:
                                cluster: ella_shards
                                timeout: 0s          # streams (exports, imports) run long
                                hash_policy:
                                  - header: {header_name: x-ella-agent}
                    http_filters:
                      - name: envoy.filters.http.router
                        typed_config:
                          "@type": type.googleapis.com/envoy.extensions.filters.http.router.v3.Router
      clusters:
        - name: ella_shards
          type: STRICT_DNS
          lb_policy: RING_HASH
          ring_hash_lb_config: {minimum_ring_size: 1024}
          common_lb_config:
            consistent_hashing_lb_config: {use_hostname_for_hashing: true}
          typed_extension_protocol_options:
            envoy.extensions.upstreams.http.v3.HttpProtocolOptions:
              "@type": type.googleapis.com/envoy.extensions.upstreams.http.v3.HttpProtocolOptions
              explicit_http_config:
                http2_protocol_options: {}
          load_assignment:
            cluster_name: ella_shards
            endpoints:
              - lb_endpoints:
                  - endpoint:
                      hostname: ella-shard-0.ella-shards.default.svc.cluster.local
                      address:
                        socket_address: {address: ella-shard-0.ella-shards.default.svc.cluster.local, port_value: 50051}
                  - endpoint:
                      hostname: ella-shard-1.ella-shards.default.svc.cluster.local
                      address:
                        socket_address: {address: ella-shard-1.ella-shards.default.svc.cluster.local, port_value: 50051}
                  - endpoint:
                      hostname: ella-shard-2.ella-shards.default.svc.cluster.local
                      address:
                        socket_address: {address: ella-shard-2.ella-shards.default.svc.cluster.local, port_value: 50051}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ella-envoy
spec:
  replicas: 2              # stateless: every replica routes an agent to the same shard
  selector:
    matchLabels: {app: ella-envoy}
  template:
    metadata:
      labels: {app: ella-envoy}
    spec:
      containers:
        - name: envoy
          image: envoyproxy/envoy:v1.28-latest
          args: ["-c", "/etc/envoy/envoy.yaml"]
          ports:
            - {name: grpc, containerPort: 50051}
          readinessProbe:
            tcpSocket: {port: 50051}
          volumeMounts:
            - {name: config, mountPath: /etc/envoy}
      volumes:
        - name: config
          configMap: {name: ella-envoy}
---
apiVersion: v1
kind: Service
metadata:
  name: ella
spec:
  selector: {app: ella-envoy}
  ports:
    - {name: grpc, port: 50051, targetPort: 50051}
