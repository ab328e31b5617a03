# A 100 000-flight campaign as a Kubernetes Indexed Job: 100 completions,
# pod i flies shard i+1 of 100 (fsmc shards count from 1, JOB_COMPLETION_INDEX
# from 0) and writes its folder on a shared volume; then run the merge Job
# below (kubectl apply -f campaign-job.yaml; kubectl wait --for=condition=complete
# job/fsmc-campaign --timeout=4h; kubectl apply -f campaign-merge-job.yaml).
#
# The image is any image with the fsmc binary at /usr/local/bin/fsmc and the
# repository's specs/ at /fsmc/specs (e.g. built FROM rust:1 with
# `cargo install --path cli`); the volume claim `fsmc-campaign` must be
# ReadWriteMany.
apiVersion: batch/v1
kind: Job
metadata:
  name: fsmc-campaign
spec:
  completionMode: Indexed
  completions: 100
  parallelism: 20
  backoffLimitPerIndex: 2   # Kubernetes ≥ 1.29; a failed index is retried on its own
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: fsmc:latest
          workingDir: /fsmc
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              K=$((JOB_COMPLETION_INDEX + 1))
              fsmc campaign specs/aerosonde_fsmc.fsmc specs/aerosonde_smc.fsmc \
                --env specs/env/realistic.fsmc \
                --flights 100000 --seed 2026 --scenario tnl,helix-wide \
                --threads 4 --shard "$K/100" --out "/out/shard-$K" > /dev/null
          resources:
            requests: { cpu: "4", memory: 512Mi }
            limits: { memory: 1Gi }
          volumeMounts:
            - { name: out, mountPath: /out }
      volumes:
        - name: out
          persistentVolumeClaim: { claimName: fsmc-campaign }
