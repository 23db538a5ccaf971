# A Kubernetes Indexed Job: pod i runs shard i of N. stride reads JOB_COMPLETION_INDEX and
# STRIDE_SHARD_COUNT (keep it equal to `completions`). Outputs go to a shared volume; after
# the Job completes, run the merge Job below (or `stride merge` anywhere the volume is mounted).
apiVersion: batch/v1
kind: Job
metadata:
  name: stride-crowd
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16          # a retried pod resumes its shard (--resume)
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: stride
          image: registry.example.org/stride:latest   # an image with the stride binary and the studies
          command: ["stride", "run", "studies/crowd-stream-montecarlo.yaml", "-o", "/results", "--resume"]
          env:
            - { name: STRIDE_SHARD_COUNT, value: "8" }
            - { name: RUST_LOG, value: info }
          resources:
            requests: { cpu: "4", memory: 1Gi }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: stride-results }
---
apiVersion: batch/v1
kind: Job
metadata:
  name: stride-crowd-merge
spec:
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: merge
          image: registry.example.org/stride:latest
          command: ["stride", "merge", "/results/crowd-stream-montecarlo"]
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: stride-results }
