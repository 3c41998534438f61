# An example set of manifests for rjcalc (README.md, "Deployment: Kubernetes"):
#   kubectl apply -k deploy/kubernetes
# Set the image to where you pushed the project's image (`docker build -t <registry>/rjcalc .`).
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: rjcalc
resources:
  - namespace.yaml
  - redis.yaml
  - dask.yaml
  - api.yaml
images:
  - name: rjcalc
    newName: registry.example.internal/rjcalc
    newTag: "0.1.0"
