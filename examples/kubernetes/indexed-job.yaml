# One vkshade job, a turntable of the bunny, rendered by the 8 pods of a Kubernetes Indexed Job
# (docs/jobs.md, "On a cluster"):
#
#   kubectl apply -f examples/kubernetes/indexed-job.yaml
#   kubectl wait --for=condition=complete --timeout=1h job/vkshade-turntable
#   kubectl apply -f examples/kubernetes/finish-job.yaml   # the contact sheet and animation
#
# Pod i (JOB_COMPLETION_INDEX=i) renders frames k with k mod 8 = i and writes
# /out/manifest.shard-i-of-8.jsonl. Kubernetes does not tell a pod the Job's completions, so
# VKSHADE_SHARDS must say it: keep it equal to `completions`. A pod that fails is replaced by
# one with the same index; with --resume it skips the frames its predecessor finished (every
# file is written atomically, so a killed pod leaves no half-written image).
#
# The image is yours to build: vkshade, a Vulkan driver (Mesa's lavapipe: mesa-vulkan-drivers
# and libvulkan1 on Debian 12, or the GPU's) and the meshes under /work. /out must be one
# folder shared by every pod: a ReadWriteMany volume (NFS, CephFS, ...).
apiVersion: batch/v1
kind: Job
metadata:
  name: vkshade-turntable
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 4
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: registry.example.org/vkshade:latest
          workingDir: /work
          command:
            - vkshade
            - render
            - tests/data/meshes/stanford-bunny.obj
            - --orbit=120
            - --size=640x480
            - "--output=/out/{view:03}.png"
            - --manifest=/out/manifest.jsonl
            - --transforms=/out/transforms.json
            - --resume
          env:
            - name: VKSHADE_SHARDS
              value: "8"
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: vkshade-out
