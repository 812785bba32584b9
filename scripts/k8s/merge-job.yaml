# The merge step of scripts/k8s/study-job.yaml: once that Job is complete,
#
#   kubectl apply -f scripts/k8s/merge-job.yaml
#   kubectl logs job/flipflow-merge
#
# writes the files of a single run of the study into /study/fig14. It refuses (exit 1,
# nothing written) when a shard is missing, incomplete or of another study.
apiVersion: batch/v1
kind: Job
metadata:
  name: flipflow-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: flipflow:latest
          workingDir: /opt/flipflow
          command: ["flipflow", "merge", "/study/fig14"]
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: flipflow-study
