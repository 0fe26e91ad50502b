#!/usr/bin/python3
"""Checks deploy/kubernetes/ and writes what `podman kube play` can run of it.

The manifests must parse, name only the images scripts/build_images.sh builds, and hang
together (every ConfigMap, Secret and claim they refer to is defined, every Service selects
pods). podman 4.3 plays Pods, Deployments, ConfigMaps and PersistentVolumeClaims, but no
StatefulSet, Service or Secret, so the output is the same fleet in those terms: one Pod per
StatefulSet replica (gazecast-0, gazecast-1) with a claim each, the Deployment as one Pod,
the Secret's values put in place, $(VAR) in args expanded as Kubernetes does, no
containerPorts (podman would publish them on the host), the replicas' stable names
without the headless Service's domain (podman's network resolves pod names, not
pod.service), and a Service in front of a Deployment as that Deployment's pod at its
container's port.
    kube_play.py OUTPUT.yaml MANIFEST.yaml...    prints what was converted and what was left out
"""
import base64
import copy
import os
import re
import sys

import yaml

IMAGES = {f"gazecast-{t}:latest" for t in ("server", "router", "bridge", "driver")}


def fail(message):
    sys.exit(f"FAILED: {message}")


def containers(pod_spec):
    return pod_spec.get("initContainers", []) + pod_spec["containers"]


def main():
    output, *manifests = sys.argv[1:]
    docs = []
    for path in manifests:
        with open(path) as f:
            docs += [(os.path.basename(path), d) for d in yaml.safe_load_all(f) if d]
    by_kind = {}
    for name, doc in docs:
        for key in ("apiVersion", "kind", "metadata"):
            if key not in doc:
                fail(f"{name}: a document without {key}")
        by_kind.setdefault(doc["kind"], {})[doc["metadata"]["name"]] = doc
    print(f"ok: {len(docs)} documents parse: " + ", ".join(
        f"{kind} {'/'.join(sorted(named))}" for kind, named in sorted(by_kind.items())))

    config_maps = by_kind.get("ConfigMap", {})
    secrets = {n: {**{k: base64.b64decode(v).decode() for k, v in d.get("data", {}).items()},
                   **d.get("stringData", {})}
               for n, d in by_kind.get("Secret", {}).items()}
    workloads = list(by_kind.get("StatefulSet", {}).values()) + list(by_kind.get("Deployment", {}).values())
    for workload in workloads:
        spec = workload["spec"]["template"]["spec"]
        labels = workload["spec"]["template"]["metadata"]["labels"]
        if workload["spec"]["selector"]["matchLabels"].items() - labels.items():
            fail(f"{workload['metadata']['name']}: its selector does not select its own pods")
        volumes = {v["name"] for v in spec.get("volumes", [])} | {
            t["metadata"]["name"] for t in workload["spec"].get("volumeClaimTemplates", [])}
        for c in containers(spec):
            for mount in c.get("volumeMounts", []):
                if mount["name"] not in volumes:
                    fail(f"{c['name']}: mounts {mount['name']}, which is no volume or claim template")
            if c["image"] not in IMAGES:
                fail(f"{workload['metadata']['name']}: image {c['image']} is not one the recipe builds")
            for ref in c.get("envFrom", []):
                if ref["configMapRef"]["name"] not in config_maps:
                    fail(f"{c['name']}: no ConfigMap {ref['configMapRef']['name']}")
            for env in c.get("env", []):
                source = env.get("valueFrom", {})
                if "secretKeyRef" in source and source["secretKeyRef"]["key"] not in secrets.get(
                        source["secretKeyRef"]["name"], {}):
                    fail(f"{c['name']}: no Secret key {source['secretKeyRef']}")
                if "configMapKeyRef" in source and source["configMapKeyRef"]["key"] not in config_maps.get(
                        source["configMapKeyRef"]["name"], {}).get("data", {}):
                    fail(f"{c['name']}: no ConfigMap key {source['configMapKeyRef']}")
        print(f"ok: {workload['kind']} {workload['metadata']['name']} names only the recipe's images "
              f"({', '.join(c['image'] for c in containers(spec))}), defined config and volumes")
    pod_labels = [w["spec"]["template"]["metadata"]["labels"] for w in workloads]
    for name, service in by_kind.get("Service", {}).items():
        selector = service["spec"]["selector"]
        if not any(selector.items() <= labels.items() for labels in pod_labels):
            fail(f"Service {name} selects no pods")
        print(f"ok: Service {name} selects pods (not run here: podman has no Services)")

    played = []
    headless = {s["metadata"]["name"] for s in by_kind.get("Service", {}).values()
                if s["spec"].get("clusterIP") == "None"}
    # A Service in front of a Deployment is, under podman, the Deployment's one pod at the
    # container's port: gazecast-router:50051 -> gazecast-router:8080.
    service_addresses = {}
    for name, service in by_kind.get("Service", {}).items():
        if name in headless:
            continue
        for deployment in by_kind.get("Deployment", {}).values():
            template = deployment["spec"]["template"]
            if not service["spec"]["selector"].items() <= template["metadata"]["labels"].items():
                continue
            ports = {p["name"]: p["containerPort"] for c in containers(template["spec"])
                     for p in c.get("ports", [])}
            for port in service["spec"]["ports"]:
                target = ports.get(port["targetPort"], port["targetPort"])
                service_addresses[f"{name}:{port['port']}"] = f"{deployment['metadata']['name']}:{target}"

    def as_played(value):
        for service in headless:  # gazecast-0.gazecast:50051 -> gazecast-0:50051
            value = value.replace(f".{service}:", ":")
        for address, pod_address in service_addresses.items():
            value = re.sub(rf"(?<![\w.-]){re.escape(address)}(?!\d)", pod_address, value)
        return value

    for config in config_maps.values():
        config = copy.deepcopy(config)
        for key, value in config.get("data", {}).items():
            config["data"][key] = as_played(value)
        played.append(config)

    def pod(name, template, claims):
        spec = copy.deepcopy(template["spec"])
        spec["hostname"] = name
        for c in containers(spec):
            for env in c.get("env", []):
                ref = env.get("valueFrom", {}).get("secretKeyRef")
                if ref:
                    del env["valueFrom"]
                    env["value"] = secrets[ref["name"]][ref["key"]]
            # Kubernetes expands $(VAR) in args from the container's environment; podman
            # does not, so expand here, as Kubernetes would.
            environment = {}
            for ref in c.get("envFrom", []):
                environment.update(config_maps[ref["configMapRef"]["name"]].get("data", {}))
            environment.update({e["name"]: e["value"] for e in c.get("env", []) if "value" in e})
            c["args"] = [as_played(re.sub(r"\$\(([A-Za-z_][A-Za-z0-9_]*)\)",
                                          lambda m: environment.get(m.group(1), m.group(0)), a))
                         for a in c.get("args", [])]
            # A containerPort is informational in Kubernetes, but podman publishes it on the
            # host, where the pods' equal ports would collide.
            c.pop("ports", None)
        spec.setdefault("volumes", [])
        for claim in claims:
            spec["volumes"].append({"name": claim, "persistentVolumeClaim": {"claimName": f"{claim}-{name}"}})
        return {"apiVersion": "v1", "kind": "Pod",
                "metadata": {"name": name, "labels": template["metadata"]["labels"]}, "spec": spec}

    for stateful in by_kind.get("StatefulSet", {}).values():
        name = stateful["metadata"]["name"]
        claims = stateful["spec"].get("volumeClaimTemplates", [])
        for i in range(stateful["spec"]["replicas"]):
            for claim in claims:
                played.append({"apiVersion": "v1", "kind": "PersistentVolumeClaim",
                               "metadata": {"name": f"{claim['metadata']['name']}-{name}-{i}"},
                               "spec": claim["spec"]})
            played.append(pod(f"{name}-{i}", stateful["spec"]["template"],
                              [c["metadata"]["name"] for c in claims]))
        print(f"ok: StatefulSet {name}: played as {stateful['spec']['replicas']} pods with a claim each")
    for deployment in by_kind.get("Deployment", {}).values():
        name = deployment["metadata"]["name"]
        played.append(pod(name, deployment["spec"]["template"], []))
        print(f"ok: Deployment {name}: played as one pod (of {deployment['spec']['replicas']})")
    with open(output, "w") as f:
        yaml.safe_dump_all(played, f, sort_keys=False)


if __name__ == "__main__":
    main()
