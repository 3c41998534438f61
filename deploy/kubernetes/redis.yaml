# Redis for the shared cache and job records: one instance, bounded (maxmemory; every rjcalc key
# has a TTL, so volatile-lru evicts the least recently used results first), an append-only file
# on a volume so that jobs also survive a restart of Redis itself.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: rjcalc-redis
  labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: redis}
spec:
  serviceName: rjcalc-redis
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: redis}
  template:
    metadata:
      labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: redis}
    spec:
      containers:
        - name: redis
          image: redis:7.0-bookworm
          args: ["--appendonly", "yes", "--save", "", "--maxmemory", "512mb",
                 "--maxmemory-policy", "volatile-lru"]
          ports: [{name: redis, containerPort: 6379}]
          readinessProbe:
            exec: {command: ["redis-cli", "ping"]}
            periodSeconds: 5
          livenessProbe:
            tcpSocket: {port: redis}
            periodSeconds: 10
          resources:
            requests: {cpu: 100m, memory: 600Mi}
            limits: {cpu: "1", memory: 768Mi}  # above maxmemory: room for buffers and the AOF
          volumeMounts: [{name: data, mountPath: /data}]
  volumeClaimTemplates:
    - metadata: {name: data}
      spec:
        accessModes: [ReadWriteOnce]
        resources: {requests: {storage: 2Gi}}
---
apiVersion: v1
kind: Service
metadata:
  name: rjcalc-redis
spec:
  selector: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: redis}
  ports: [{name: redis, port: 6379, targetPort: redis}]
