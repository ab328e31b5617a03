# Merges the 100 shard folders written by campaign-job.yaml (same image and
# volume) into /out/merged: report.json, flights.csv, shard-1-of-1.json, plots
# (worst_path: the worst flight flown again from the specs the shards
# recorded, relative to workingDir /fsmc). A missing shard (a failed index)
# fails the merge with its name, and nothing is written.
apiVersion: batch/v1
kind: Job
metadata:
  name: fsmc-campaign-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: fsmc:latest
          workingDir: /fsmc
          command: ["/bin/sh", "-c"]
          args:
            - fsmc campaign merge /out/shard-* --out /out/merged
          resources:
            requests: { cpu: "1", memory: 1Gi }
            limits: { memory: 2Gi }
          volumeMounts:
            - { name: out, mountPath: /out }
      volumes:
        - name: out
          persistentVolumeClaim: { claimName: fsmc-campaign }
