# A Monte Carlo study as a Kubernetes Indexed Job: each pod runs one shard
# (JOB_COMPLETION_INDEX of `completions`, passed as --shards) and writes its shard file to
# the shared volume; merge afterwards with `spinsat montecarlo merge /out`.
# Keep `completions` and --shards equal. Replace the image and the claim with yours.
apiVersion: batch/v1
kind: Job
metadata:
  name: spinsat-montecarlo
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  backoffLimit: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: spinsat
          image: registry.example.org/spinsat:0.1.0
          command: ["spinsat"]
          args:
            - montecarlo
            - --case=unfold-te0.01
            - --runs=100000
            - --seed=1
            - --shards=16
            - --out=/out/unfold-te0.01
          env:
            - name: RAYON_NUM_THREADS
              value: "1"
          resources:
            requests: { cpu: "1", memory: 256Mi }
            limits: { cpu: "1", memory: 512Mi }
          volumeMounts:
            - { name: out, mountPath: /out }
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: spinsat-results
