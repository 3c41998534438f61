# The Dask cluster for sweep points and optimiser generations: the project's own image running
# the `distributed` package's `dask scheduler` and `dask worker` commands (one single-threaded
# worker process per pod: the analyses are CPU-bound and hold the GIL).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rjcalc-dask-scheduler
  labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: dask-scheduler}
spec:
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: dask-scheduler}
  template:
    metadata:
      labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: dask-scheduler}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, runAsGroup: 10001}
      containers:
        - name: scheduler
          image: rjcalc
          command: ["dask", "scheduler", "--port", "8786", "--dashboard-address", ":8787"]
          ports: [{name: dask, containerPort: 8786}, {name: status, containerPort: 8787}]
          readinessProbe:  # distributed's HTTP server answers /health ("ok")
            httpGet: {path: /health, port: status}
            periodSeconds: 5
          livenessProbe:
            httpGet: {path: /health, port: status}
            initialDelaySeconds: 10
            periodSeconds: 10
          resources:
            requests: {cpu: 250m, memory: 512Mi}
            limits: {cpu: "1", memory: 1Gi}
---
apiVersion: v1
kind: Service
metadata:
  name: rjcalc-dask-scheduler
spec:
  selector: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: dask-scheduler}
  ports: [{name: dask, port: 8786, targetPort: dask}]
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rjcalc-dask-worker
  labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: dask-worker}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: dask-worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: rjcalc, app.kubernetes.io/component: dask-worker}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, runAsGroup: 10001}
      containers:
        - name: worker
          image: rjcalc
          # the preload starts the worker's own pool of computing processes, which a daemonic
          # worker process cannot have: hence DAEMON=False; the container's limit bounds memory
          command: ["dask", "worker", "tcp://rjcalc-dask-scheduler:8786", "--nworkers", "1",
                    "--nthreads", "1", "--preload", "rjcalc_service.dask_tasks",
                    "--dashboard-address", ":8789"]
          env:
            - {name: DASK_DISTRIBUTED__WORKER__DAEMON, value: "False"}
          ports: [{name: status, containerPort: 8789}]
          readinessProbe:
            httpGet: {path: /health, port: status}
            periodSeconds: 5
          livenessProbe:
            httpGet: {path: /health, port: status}
            initialDelaySeconds: 20
            periodSeconds: 10
          resources:
            requests: {cpu: "1", memory: 1Gi}
            limits: {cpu: "1", memory: 2Gi}
