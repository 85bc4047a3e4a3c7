# A guk sweep as a Kubernetes Indexed Job: one pod per point, each running
#   guk run /spool/sweep.json --point $JOB_COMPLETION_INDEX --out /spool/points/$JOB_COMPLETION_INDEX
# from the project's image (docker/Dockerfile), on a volume every pod shares (ReadWriteMany), the
# same layout as the Slurm spool; `guk import /spool --db DB` then stores the finished points.
#
# NOT RUNNABLE HERE: this machine has no Kubernetes cluster, so the manifest is written from
# the Indexed Job documentation and never applied by the tests. To use it:
#   1. guk run SWEEP --list | wc -l                  -> N, the number of points
#      and write the expanded sweep to the volume as sweep.json: the Slurm path does that with
#      `guk sweep submit SWEEP --slurm --spool DIR`; without Slurm, copy a server's DIR/ID or
#      write {"kind": "sweep", "scenario": {…}, "points": [the "params" of each --list line]}.
#   2. set completions (= N) and parallelism below, the image, and the claim name;
#   3. kubectl apply -f docker/k8s-sweep-job.yaml; kubectl wait --for=condition=complete job/guk-sweep
#   4. guk import /path/of/the/volume --db data/guk.db
apiVersion: batch/v1
kind: Job
metadata:
  name: guk-sweep
spec:
  completionMode: Indexed
  completions: 20          # N: one index per point, 0 … N − 1
  parallelism: 4           # pods at once (the Slurm path's --slurm-max-parallel)
  backoffLimitPerIndex: 1  # a point that fails is retried once, the others go on
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: point
          image: guk-formation:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec guk run /spool/sweep.json --point "$JOB_COMPLETION_INDEX"
              --out "/spool/points/$JOB_COMPLETION_INDEX" > "/spool/logs/$JOB_COMPLETION_INDEX.out" 2>&1
          resources:
            requests: {cpu: "1", memory: 256Mi}
            limits: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: spool, mountPath: /spool}
      volumes:
        - name: spool
          persistentVolumeClaim:
            claimName: guk-spool   # ReadWriteMany, holding sweep.json, points/ and logs/
