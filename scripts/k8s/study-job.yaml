# A flipflow study as a Kubernetes Indexed Job: pod I of `completions` runs shard I/N.
#
#   kubectl apply -f scripts/k8s/study-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/flipflow-study
#   kubectl apply -f scripts/k8s/merge-job.yaml
#
# Change, together: `completions` and `parallelism` (N), FLIPFLOW_SHARD_COUNT (the same
# N: Kubernetes puts only the index, JOB_COMPLETION_INDEX, into the pod), the image (one
# with the flipflow binary and the worlds/ folder) and the command's arguments. Every
# pod writes OUT/shard-I-of-N/ on the shared volume; a pod restarted after an eviction
# or a node loss skips its shard when it is already complete. Kubernetes sends SIGTERM
# before it kills a pod (terminationGracePeriodSeconds): flipflow finishes the shard's
# files, marked incomplete, and exits with 143, which backoffLimitPerIndex retries.
apiVersion: batch/v1
kind: Job
metadata:
  name: flipflow-study
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      terminationGracePeriodSeconds: 60
      containers:
        - name: shard
          image: flipflow:latest
          workingDir: /opt/flipflow
          command: ["flipflow"]
          args:
            - sweep
            - worlds/baseline.ron
            - --omega
            - "40:130:91"
            - --vary
            - machine.panel.stiffness_n_per_m=3600,7200,14400
            - --out
            - /study/fig14
          env:
            # Take the shard from JOB_COMPLETION_INDEX (never without this).
            - name: FLIPFLOW_SHARD
              value: auto
            - name: FLIPFLOW_SHARD_COUNT
              value: "4"
            - name: RAYON_NUM_THREADS
              value: "1"
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            # A ReadWriteMany claim that every pod (and the merge) mounts.
            claimName: flipflow-study
