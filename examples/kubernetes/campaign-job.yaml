# A Kubernetes Indexed Job: one cfbs campaign shard per completion index (0-based, so
# shard index + 1 of the completions), the same command as examples/slurm/campaign.sbatch.
# Then: cfbs campaign merge /results/shard-* --out /results/campaign
apiVersion: batch/v1
kind: Job
metadata:
  name: cfbs-campaign
spec:
  completions: 16
  parallelism: 16
  completionMode: Indexed
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: cfbs
          image: registry.example.org/cfbs:0.1
          command: ["/bin/sh", "-c"]
          args:
            - cfbs campaign /campaign/campaign.toml
              --out /results/shard-$((JOB_COMPLETION_INDEX + 1))
              --shard $((JOB_COMPLETION_INDEX + 1))/16 --jobs 4 --resume
          resources:
            requests: { cpu: "4", memory: 2Gi }
          volumeMounts:
            - { name: campaign, mountPath: /campaign }
            - { name: results, mountPath: /results }
      volumes:
        - name: campaign
          configMap: { name: cfbs-campaign }
        - name: results
          persistentVolumeClaim: { claimName: cfbs-results }
