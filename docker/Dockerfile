# guk-formation in a container, built with the same dependency script as the README and CI.
#   docker build -f docker/Dockerfile -t guk .
#   buildah bud --format docker -f docker/Dockerfile -t guk .   # Docker format keeps the HEALTHCHECK
#   GUK_TOKEN=$(openssl rand -hex 16) docker compose -f docker/compose.yaml up     # see compose.yaml
#   docker run --rm -e GUK_TOKEN=… -p 127.0.0.1:8080:8080 -v guk-data:/data guk
#   docker run --rm -v "$PWD/out:/out" guk run paper-fig3 --out /out/paper-fig3
# The build stage has the compilers and builds `guk` alone (install-deps.sh --build; the tests run
# outside the image, and tests/docker/image_test.sh compares the image's CSV with `guk run`'s
# bytes); the runtime stage has only the shared libraries `guk` links (install-deps.sh --runtime)
# and runs as an unprivileged user.

FROM debian:bookworm AS build
# Where the network between the build and the npm registry re-signs TLS with a CA of its own:
# that CA's bundle for npm, e.g. the host's, mounted read-only (`buildah bud --volume
# /etc/ssl/certs:/etc/ssl/host-certs:ro --build-arg
# NODE_EXTRA_CA_CERTS=/etc/ssl/host-certs/ca-certificates.crt`). Not at /etc/ssl/certs itself,
# where the image's own ca-certificates package writes.
ARG NODE_EXTRA_CA_CERTS
WORKDIR /src
# The packages first, from the script alone, so that this layer survives source changes.
COPY docker/install-deps.sh docker/install-deps.sh
RUN bash docker/install-deps.sh --build && rm -rf /var/lib/apt/lists/*
COPY CMakeLists.txt ./
COPY engine engine
COPY server server
COPY web web
# web/node_modules from the lock file, without the test tools (uPlot and CodeMirror are served
# from it).
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGUK_BUILD_TESTS=OFF \
    && cmake --build build -j"$(nproc)" --target guk \
    && (cd web && npm ci --omit=dev --no-audit --no-fund)

FROM debian:bookworm AS runtime
COPY docker/install-deps.sh /tmp/install-deps.sh
RUN bash /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh \
    && groupadd --system --gid 10001 guk \
    && useradd --system --uid 10001 --gid 10001 --home-dir /data --shell /usr/sbin/nologin guk \
    && mkdir -p /data && chown 10001:10001 /data
COPY --from=build /src/build/server/guk /usr/local/bin/guk
COPY --from=build /src/web /usr/share/guk/web
# By number, so that a runtime that checks for a non-root user (Kubernetes' runAsNonRoot) can.
USER 10001:10001
WORKDIR /data
VOLUME /data
EXPOSE 8080
# Configuration by GUK_* variables alone (guk serve --help lists them), so that every one of them,
# these four included, can be changed with `docker run -e` or compose; GUK_TOKEN comes from there.
# Inside the container the server listens on every interface of the container's own network;
# publish it on 127.0.0.1 unless told otherwise.
ENV GUK_HOST=0.0.0.0 GUK_PORT=8080 GUK_DB=/data/guk.db GUK_WEB=/usr/share/guk/web
# bash's /dev/tcp: no HTTP client needed in the image. The OCI image format has no health check:
# build in Docker format (buildah bud --format docker) to keep it.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/${GUK_PORT:-8080} && printf 'GET /api/health HTTP/1.0\\r\\nHost: localhost\\r\\n\\r\\n' >&3 && grep -q '\"status\":\"ok\"' <&3"]
ENTRYPOINT ["guk"]
# No flags: a flag would win over its GUK_* variable.
CMD ["serve"]
