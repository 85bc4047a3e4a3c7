# guk-formation in a container: the same dependency script as the README and CI.
#   docker build -f docker/Dockerfile -t guk .
#   docker run --rm -p 8080:8080 -v guk-data:/data guk          # the server and dashboard
#   docker run --rm -v "$PWD/out:/out" guk run paper-fig3 --out /out/paper-fig3
FROM debian:bookworm

WORKDIR /src
COPY docker/install-deps.sh docker/install-deps.sh
RUN bash docker/install-deps.sh && rm -rf /var/lib/apt/lists/*

COPY . .
# Once more with the sources in place: installs web/node_modules from the lock file.
RUN bash docker/install-deps.sh \
    && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGUK_BUILD_TESTS=OFF \
    && cmake --build build -j"$(nproc)" --target guk \
    && install -m 0755 build/server/guk /usr/local/bin/guk \
    && mkdir -p /usr/share/guk && cp -r web /usr/share/guk/web

EXPOSE 8080
VOLUME /data
WORKDIR /work
ENTRYPOINT ["guk"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--db", "/data/guk.db", "--web", "/usr/share/guk/web"]
