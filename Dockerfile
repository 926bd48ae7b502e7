# termscope: the web app (`termscope serve --host 0.0.0.0` on port 8000).
# Reports go to a SQLite file in /data (a volume) unless DATABASE_URL names PostgreSQL
# (psycopg comes with the postgres extra); TERMSCOPE_REDIS_URL shares the caches.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    TERMSCOPE_DATA_DIR=/data

WORKDIR /srv/termscope

# Dependencies first (a layer that survives code edits), then the code.
COPY pyproject.toml README.md ./
COPY app ./app
RUN pip install --no-cache-dir -e '.[postgres]' \
    && useradd --create-home --uid 10001 termscope \
    && mkdir -p /data \
    && chown termscope /data
COPY . .

USER 10001
EXPOSE 8000
VOLUME ["/data"]
HEALTHCHECK --interval=30s --timeout=5s \
    CMD ["python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=4)"]
CMD ["termscope", "serve", "--host", "0.0.0.0", "--port", "8000"]
