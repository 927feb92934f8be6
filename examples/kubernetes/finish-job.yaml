# After examples/kubernetes/indexed-job.yaml has completed: one pod runs the whole job with
# --resume, renders nothing (the shards' manifests record every frame) and makes the contact
# sheet and the animation from the shards' files. It is a plain Job (no JOB_COMPLETION_INDEX),
# so vkshade runs the job unsharded and writes /out/manifest.jsonl with every frame.
apiVersion: batch/v1
kind: Job
metadata:
  name: vkshade-turntable-finish
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: finish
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
            - --sheet=/out/sheet.png
            - --animation=/out/turntable.png
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: vkshade-out
