# The API: replicas behind one Service. They share the result cache and the job records in
# Redis, so any replica answers any poll or DELETE, and send sweep points to the Dask cluster.
# Readiness is /readyz (presets warm, Redis answering: a replica whose Redis is down leaves the
# Service until it answers again); liveness is /livez (the event loop answers: it does not
# depend on Redis, which a restart would not bring back).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rjcalc-api
  labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: api}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: api}
  template:
    metadata:
      labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: api}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, runAsGroup: 10001}
      terminationGracePeriodSeconds: 30
      containers:
        - name: api
          image: rjcalc
          ports: [{name: http, containerPort: 8000}]
          env:
            - {name: RJCALC_REDIS_URL, value: "redis://rjcalc-redis:6379/0"}
            - {name: RJCALC_DASK_SCHEDULER, value: "tcp://rjcalc-dask-scheduler:8786"}
            - {name: RJCALC_WORKERS, value: "2"}  # match the CPU limit
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /livez, port: http}
            initialDelaySeconds: 20
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          startupProbe:  # the warm-up computes the presets' results: up to RJCALC_WARM_TIMEOUT_S
            httpGet: {path: /livez, port: http}
            periodSeconds: 2
            failureThreshold: 30
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 2Gi}
          securityContext: {allowPrivilegeEscalation: false, readOnlyRootFilesystem: false}
---
apiVersion: v1
kind: Service
metadata:
  name: rjcalc-api
spec:
  selector: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: api}
  ports: [{name: http, port: 80, targetPort: http}]
