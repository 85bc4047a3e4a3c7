# guk-formation in a container: the same dependency script as the README and CI.
#   docker build -f docker/Dockerfile -t guk .
#   docker run --rm -v "$PWD/out:/work/out" guk run paper-fig3 --out /work/out/paper-fig3
FROM debian:bookworm

WORKDIR /src
COPY docker/install-deps.sh docker/install-deps.sh
RUN bash docker/install-deps.sh && rm -rf /var/lib/apt/lists/*

COPY . .
# Again, now that web/package-lock.json is here: npm ci for the web client (uPlot).
RUN bash docker/install-deps.sh && rm -rf /var/lib/apt/lists/*
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGUK_BUILD_TESTS=OFF \
    && cmake --build build -j"$(nproc)" --target guk \
    && install -m 0755 build/server/guk /usr/local/bin/guk

WORKDIR /work
ENTRYPOINT ["guk"]
CMD ["run", "paper-fig3", "--out", "/work/out/paper-fig3"]
